"""Figures from noise-free evaluation rollouts (rollouts/trial_NNNNNN.parquet).

For each hand × object one representative run per CPG (``pick_runs``: by default the seed whose
final reward is nearest the median over seeds) and its last rollout:
contact states (Figs 6, 7, 11, 14), fingertip paths (Figs 8, 12), joint trajectories (Figs 9, 13);
and the out-vector samples beside the paper's Table 5.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from cpg_lab.records import (CONTACT, CONTACT_STATES, CONTROL_DT, FINGERS, STEP, TIME, contact_fractions, dof_column,
                              tip_column)

from .. import paper_values
from ..measures import one_swing, rollout_time, slot_label  # noqa: F401 - one_swing: the figure's name too
from ..loading import SLOTS, Runs
from ..selection import out_vector_cell
from .common import (FINGER_COLOURS, cpg_label, cpgs_of, hand_label, objects_of, pick_runs, plt)

def _chosen_rollouts(runs: Runs, hand, obj, pick="median", trial=None):
    for _, info in pick_runs(runs, hand, obj, pick).iterrows():
        ro = runs.rollout(info["run"], trial)
        if ro is None:
            ro = runs.rollout(info["run"])
        if ro is not None:
            yield info, ro


def _title(hand, obj_row) -> str:
    return f"{hand_label(hand)}, {obj_row['size']} {obj_row['shape']}"


# --- contact states ---------------------------------------------------------------------------

def contact_data(runs: Runs, hand, obj, pick="median", trial=None) -> pd.DataFrame:
    """Per chosen run (one per CPG) × step: contact state 0 none, 1 index, 2 thumb, 3 both."""
    parts = []
    for info, ro in _chosen_rollouts(runs, hand, obj, pick, trial):
        if CONTACT not in ro.columns:
            continue
        parts.append(pd.DataFrame({
            "run": info["run"], "cpg": info["cpg"], "seed": info["seed"],
            "rollout_trial": ro["rollout_trial"].to_numpy(), STEP: ro[STEP].to_numpy(),
            TIME: rollout_time(ro, info["control_dt"]), CONTACT: ro[CONTACT].to_numpy().astype(int),
            "size": info["size"], "shape": info["shape"]}))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        columns=["run", "cpg", "seed", "rollout_trial", STEP, TIME, CONTACT, "size", "shape"])


def plot_contacts(data: pd.DataFrame, hand):
    cpgs = cpgs_of(data)
    fig, axes = plt.subplots(len(cpgs), 1, figsize=(8, 1.5 * len(cpgs) + 0.8), sharex=True,
                             squeeze=False)
    for ax, cpg in zip(axes[:, 0], cpgs):
        d = data[data["cpg"] == cpg]
        ax.step(d[TIME], d[CONTACT], where="post", color="k", lw=1)
        ax.fill_between(d[TIME], 0, d[CONTACT], step="post", alpha=0.15)
        ax.set_yticks(range(len(CONTACT_STATES)), CONTACT_STATES)
        ax.set_ylim(-0.3, 3.3)
        info = ", ".join(f"{s} {f:.0%}" for s, f in zip(CONTACT_STATES, contact_fractions(d[CONTACT])))
        ax.set_title(f"{cpg_label(cpg)} (seed {d['seed'].iloc[0]}, trial {d['rollout_trial'].iloc[0]}): "
                     f"{info}", fontsize=8, loc="left")
        ax.set_ylabel("contact")
    axes[-1, 0].set_xlabel("time (s)")
    if len(data):
        fig.suptitle(f"Contact states — {_title(hand, data.iloc[0])}")
    fig.tight_layout()
    return fig


# --- fingertip paths --------------------------------------------------------------------------

def fingertip_data(runs: Runs, hand, obj, pick="median", trial=None) -> pd.DataFrame:
    """Per chosen run × finger × step: tip position (m) in the object's hinge frame (axis z)."""
    parts = []
    for info, ro in _chosen_rollouts(runs, hand, obj, pick, trial):
        for f in FINGERS:
            cols = [tip_column(f, a) for a in "xyz"]
            if not all(c in ro.columns for c in cols):
                continue
            parts.append(pd.DataFrame({
                "run": info["run"], "cpg": info["cpg"], "seed": info["seed"], "finger": f,
                STEP: ro[STEP].to_numpy(), "x": ro[cols[0]].to_numpy(),
                "y": ro[cols[1]].to_numpy(), "z": ro[cols[2]].to_numpy(),
                "shape": info["shape"], "size": info["size"], "size_m": info["size_m"],
                "height_m": info.get("height_m", np.nan)}))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        columns=["run", "cpg", "seed", "finger", STEP, "x", "y", "z", "shape", "size", "size_m",
                 "height_m"])


def _outline_2d(ax, shape, d):
    from matplotlib.patches import Circle, Rectangle
    if not np.isfinite(d):
        return None
    if shape == "cube":
        p = Rectangle((-d / 2, -d / 2), d, d, facecolor="0.8", edgecolor="0.4", label="object")
    else:  # sphere, cylinder (axis = hinge = z): a circle of the radius in the palm's plane
        p = Circle((0, 0), d, facecolor="0.8", edgecolor="0.4", label="object")
    ax.add_patch(p)
    return p


def _outline_3d(ax, shape, d, height=None):
    if not np.isfinite(d):
        return
    kw = dict(color="0.55", lw=0.8)
    u = np.linspace(0, 2 * np.pi, 60)
    if shape == "sphere":
        for a in np.linspace(0, np.pi, 4, endpoint=False):     # meridians
            ax.plot(d * np.cos(u) * np.cos(a), d * np.cos(u) * np.sin(a), d * np.sin(u), **kw)
        for zf in (-0.5, 0.0, 0.5):                              # parallels
            rr = d * math.sqrt(1 - zf ** 2)
            ax.plot(rr * np.cos(u), rr * np.sin(u), np.full_like(u, zf * d), **kw)
    elif shape == "cylinder":
        h = height if height else 2 * d
        for z in (-h / 2, h / 2):
            ax.plot(d * np.cos(u), d * np.sin(u), np.full_like(u, z), **kw)
        for a in np.linspace(0, 2 * np.pi, 6, endpoint=False):
            ax.plot([d * np.cos(a)] * 2, [d * np.sin(a)] * 2, [-h / 2, h / 2], **kw)
    else:  # cube of edge d
        e = d / 2
        corners = np.array([[x, y, z] for x in (-e, e) for y in (-e, e) for z in (-e, e)])
        for i in range(8):
            for j in range(i + 1, 8):
                if np.sum(corners[i] != corners[j]) == 1:
                    ax.plot(*zip(corners[i], corners[j]), **kw)


def plot_fingertips(data: pd.DataFrame, hand):
    """Top row 3D paths, bottom row the palm's plane (x–y); a column per CPG. The outline is the
    object at angle 0 (cylinder height from object.height, else 2 × radius as the physics)."""
    cpgs = cpgs_of(data)
    n = max(len(cpgs), 1)
    fig = plt.figure(figsize=(3.6 * n, 7.2))
    for j, cpg in enumerate(cpgs):
        d = data[data["cpg"] == cpg]
        shape, dim = d["shape"].iloc[0], float(d["size_m"].iloc[0])
        ax3 = fig.add_subplot(2, n, j + 1, projection="3d")
        ax2 = fig.add_subplot(2, n, n + j + 1)
        h = float(d["height_m"].iloc[0]) if "height_m" in d.columns else float("nan")
        _outline_3d(ax3, shape, dim, h if np.isfinite(h) else None)
        _outline_2d(ax2, shape, dim)
        for f in FINGERS:
            e = d[d["finger"] == f]
            if e.empty:
                continue
            ax3.plot(e["x"], e["y"], e["z"], color=FINGER_COLOURS[f], lw=1, label=f)
            ax2.plot(e["x"], e["y"], color=FINGER_COLOURS[f], lw=1, label=f)
        ax3.set_title(f"{cpg_label(cpg)} (seed {d['seed'].iloc[0]})", fontsize=9)
        ax3.set_xlabel("x (m)")
        ax3.set_ylabel("y (m)")
        ax3.set_zlabel("z (m)")
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_xlabel("x (m)")
        ax2.set_ylabel("y (m)")
        ax2.set_title("palm plane (x–y)", fontsize=9)
        ax2.grid(alpha=0.3)
        if j == 0:
            ax2.legend(fontsize=7, loc="best")
    if len(data):
        fig.suptitle(f"Fingertip paths, object at the origin — {_title(hand, data.iloc[0])}")
    fig.tight_layout()
    return fig


# --- joint trajectories -----------------------------------------------------------------------

def joint_data(runs: Runs, hand, obj, pick="median", trial=None, slots=SLOTS) -> pd.DataFrame:
    """Per chosen run × slot × step: desired and real joint angle (degrees)."""
    parts = []
    for info, ro in _chosen_rollouts(runs, hand, obj, pick, trial):
        t = rollout_time(ro, info["control_dt"])
        for s in slots:
            if dof_column("q", s) not in ro.columns:
                continue
            qd = ro[dof_column("q_des", s)] if dof_column("q_des", s) in ro.columns else np.nan
            parts.append(pd.DataFrame({
                "run": info["run"], "cpg": info["cpg"], "seed": info["seed"], "slot": s,
                "label": slot_label(s, info.get("thumb_opposition")),
                STEP: ro[STEP].to_numpy(), TIME: t,
                "q_des": np.degrees(np.asarray(qd, dtype=float)),
                "q": np.degrees(ro[dof_column("q", s)].to_numpy(dtype=float)),
                "size": info["size"], "shape": info["shape"]}))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        columns=["run", "cpg", "seed", "slot", "label", STEP, TIME, "q_des", "q", "size", "shape"])


def plot_joints(data: pd.DataFrame, hand):
    """Rows DOF slots, columns CPGs: desired (dashed) vs real (solid)."""
    cpgs = cpgs_of(data)
    slots = [s for s in SLOTS if s in set(data["slot"])] if len(data) else list(SLOTS)
    fig, axes = plt.subplots(len(slots), max(len(cpgs), 1), figsize=(3.4 * max(len(cpgs), 1),
                             1.9 * len(slots) + 0.8), sharex=True, squeeze=False)
    for j, cpg in enumerate(cpgs):
        for i, s in enumerate(slots):
            ax = axes[i][j]
            d = data[(data["cpg"] == cpg) & (data["slot"] == s)]
            ax.plot(d[TIME], d["q_des"], "--", color="0.35", lw=1, label="desired")
            ax.plot(d[TIME], d["q"], color="tab:blue", lw=1, label="real")
            if i == 0:
                ax.set_title(f"{cpg_label(cpg)} (seed {d['seed'].iloc[0] if len(d) else '?'})", fontsize=9)
            if j == 0:
                lab = d["label"].iloc[0] if len(d) else s
                ax.set_ylabel(f"{lab} (deg)")
            if i == len(slots) - 1:
                ax.set_xlabel("time (s)")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="best")
    if len(data):
        fig.suptitle(f"Desired vs real joint angles — {_title(hand, data.iloc[0])}")
    fig.tight_layout()
    return fig


# --- out vector (Table 5) ---------------------------------------------------------------------

def out_vector_data(runs: Runs, hand=None, cpg=None, slot="FE_I", skip=100,
                    pick="median") -> pd.DataFrame:
    """The paper's Table 5 and, beside it, one swing of ``out.<slot>`` (``measures.one_swing``: one
    period from a peak) of a rollout per sphere.

    Defaults follow the paper (``selection.out_vector_cell``): the DLR hand, spheres, CPG-H. Long
    format: source ('paper'/'run'), object, size, sample, phase ('approach' = falling to the minimum,
    'away' = rising after it), value, run.
    """
    rows, control_dt = [], CONTROL_DT   # the runs' own control step where a run is drawn
    t5 = paper_values.table5()
    for col in [c for c in t5.columns if c not in ("sample", "phase")]:
        shape, size = col.split("_", 1)
        for _, e in t5.iterrows():
            rows.append({"source": "paper", "object": col, "size": size, "shape": shape,
                         "sample": int(e["sample"]), "phase": e["phase"], "value": float(e[col]),
                         "run": None})
    hand, cpg, r = out_vector_cell(runs, hand, cpg)
    if len(r):
        for obj, size, shape in objects_of(r):
            chosen = pick_runs(runs, hand, obj, pick)
            chosen = chosen[chosen["cpg"] == cpg]
            if chosen.empty:
                continue
            info = chosen.iloc[0]
            ro = runs.rollout(info["run"])
            if ro is None or dof_column("out", slot) not in ro.columns:
                continue
            control_dt = info["control_dt"]
            seg, _, imin = one_swing(ro[dof_column("out", slot)].to_numpy(), skip)
            for k, v in enumerate(seg):
                rows.append({"source": "run", "object": obj, "size": size, "shape": shape,
                             "sample": k, "phase": "approach" if k <= imin else "away",
                             "value": float(v), "run": info["run"]})
    d = pd.DataFrame(rows)
    d.attrs.update({"hand": hand, "cpg": cpg, "slot": slot, "control_dt": control_dt})
    return d


def out_vector_wide(data: pd.DataFrame) -> pd.DataFrame:
    """Side-by-side CSV: sample, paper columns (with phase), run columns (with phase)."""
    wide = []
    for src, g in data.groupby("source", sort=False):
        v = g.pivot_table(index="sample", columns="object", values="value", aggfunc="first")
        v.columns = [f"{src}.{c}" for c in v.columns]
        ph = g.groupby("sample")["phase"].first().rename(f"{src}.phase")
        wide.append(pd.concat([ph, v], axis=1))
    return pd.concat(wide, axis=1).reset_index() if wide else pd.DataFrame()


def plot_out_vector(data: pd.DataFrame):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, src in zip(axes, ("paper", "run")):
        d = data[data["source"] == src]
        for obj, g in d.groupby("object", sort=False):
            g = g.sort_values("sample")
            ax.plot(g["sample"], g["value"], "o-", ms=3, lw=1, label=obj.replace("_", " "))
        ax.set_xlabel(f"sample ({data.attrs.get('control_dt', CONTROL_DT):g} s steps)")
        ax.grid(alpha=0.3)
        if len(d):
            ax.legend(fontsize=7)
    a = data.attrs
    axes[0].set_ylabel("out (normalised)")
    axes[0].set_title("paper, Table 5 (DLR/HIT II, index PIP, CPG out)", fontsize=9)
    axes[1].set_title(f"this run: {dof_column('out', a.get('slot', 'FE_I'))} — {hand_label(a.get('hand'))}, "
                      f"{cpg_label(a.get('cpg'))}, one swing", fontsize=9)
    fig.tight_layout()
    return fig


# the per-object rollout figures by kind (figures.common.DETAIL_KINDS, but the gates): (data, plot)
ROLLOUT_FIGURES = {"contacts": (contact_data, plot_contacts), "fingertips": (fingertip_data, plot_fingertips),
                   "joints": (joint_data, plot_joints)}
