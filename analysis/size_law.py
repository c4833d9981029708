"""Which size law the task follows. The paper (Sect. 4) reads its falling rewards with size as kinematic:
small objects earn more "because the fingers have to cover a smaller distance" — a stroke of the index
moves its tip a distance d set by the finger, and turns an object of radius r by about d / r. Here a
rollout is taken apart into the terms of that law, so that each can be compared across sizes:

    rotation = strokes × rotation per stroke + the thumb's alone + coast,   rotation per stroke = transmission × travel / r

- ``strokes``: the index's flexion cycles in the trial (upward crossings of its mean angle);
- ``rotation per stroke``: the rotation (in the trial's net sense) made in steps that end with the index
  touching, over the strokes;
- ``travel``: the index tip's path length while it touches the object, per stroke;
- ``transmission``: rotation per stroke × r / travel (1: the object's surface follows the tip, no slip);
- ``grip``: μ F̄ / (τ_h / r), the friction the index's mean normal force F̄ in contact can carry over the
  tangential force the hinge's Coulomb torque τ_h needs at the radius (> 1: the hinge alone does not stop it);
- ``coast_share``: the share of the rotation made in steps without a finger on the object.

``size_exponent`` fits b in y ∝ r^b, one level per shape × CPG (the paper's Tables vary size within
each), with its 95% t interval; the kinematic law with a fixed finger is b = −1 for rotation per stroke
and b = 0 for travel and strokes. Pure functions over arrays, then frames over runs (docs/reproduction.md,
"What turns the object").
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from cpg_lab.model.objects import object_radius
from cpg_lab.records import CONTACT, OBJECT_ANGLE, coast_share, dof_column, force_column, tip_column

from .keys import SPLIT_KEYS, split_groups, split_label, varying_split_keys
from .markdown import table as markdown_table
from .measures import mean_upcrossings
from .statistics import t_quantile

INDEX_TOUCHING = (1, 3)   # contact states in which the index touches the object (records.CONTACT_STATES)
LAW_COLUMNS = ["strokes", "rotation", "rotation_per_stroke", "travel_per_stroke", "transmission", "grip",
               "coast_share", "lever_m"]


def index_strokes(q_des_index: np.ndarray) -> int:
    """Flexion strokes of the index along a rollout: the upward crossings of its desired angle's mean (one a
    cycle). The CPG's command, not the sensed angle: a contact's jolt makes the sensed angle cross its mean
    again within a stroke."""
    return len(mean_upcrossings(np.asarray(q_des_index, dtype=float))[0])


def tip_travel(tip_xyz: np.ndarray, touching: np.ndarray) -> float:
    """Path length (m) of a fingertip while it touches the object: the sum of |Δtip| over the steps that
    begin and end in contact (a touch-down or a lift-off moves the tip off the surface, not along it)."""
    tip = np.asarray(tip_xyz, dtype=float)
    on = np.asarray(touching, dtype=bool)
    step = np.linalg.norm(np.diff(tip, axis=0), axis=1)
    return float(step[on[:-1] & on[1:]].sum())


def grip_ratio(force_in_contact: np.ndarray, mu: float, hinge_torque: float, radius: float) -> float:
    """μ F̄ / (τ_h / r): the tangential force the mean normal force in contact can carry over the one the
    hinge's Coulomb torque needs at the object's radius."""
    f = np.asarray(force_in_contact, dtype=float)
    return float(mu * f.mean() / (hinge_torque / radius)) if len(f) and hinge_torque > 0 else np.nan


def law_terms(ro: pd.DataFrame, radius: float, mu: float, hinge_torque: float) -> dict:
    """The law's terms (LAW_COLUMNS) of one rollout: index strokes, |net rotation| (rad), rotation per
    stroke, tip travel per stroke (m), transmission, grip, coast share, and the tip's mean distance from
    the hinge axis while it touches (m)."""
    contact = ro[CONTACT].to_numpy().astype(int)
    index_on = np.isin(contact, INDEX_TOUCHING)
    angle = ro[OBJECT_ANGLE].to_numpy(dtype=float)
    tip = ro[[tip_column("index", a) for a in "xyz"]].to_numpy(dtype=float)
    strokes = index_strokes(ro[dof_column("q_des", "FE_I")].to_numpy())
    rotation = abs(angle[-1] - angle[0])
    sense = np.sign(angle[-1] - angle[0]) or 1.0
    pushed = float(sense * np.diff(angle)[index_on[1:]].sum())  # turned in steps that end with the index on
    per_stroke = pushed / strokes if strokes else np.nan
    travel = tip_travel(tip, index_on) / strokes if strokes else np.nan
    return {"strokes": strokes, "rotation": rotation, "rotation_per_stroke": per_stroke,
            "travel_per_stroke": travel,
            "transmission": per_stroke * radius / travel if strokes and travel > 0 else np.nan,
            "grip": grip_ratio(ro[force_column("index")].to_numpy()[index_on], mu, hinge_torque, radius),
            "coast_share": coast_share(angle, contact),
            "lever_m": float(np.hypot(tip[index_on, 0], tip[index_on, 1]).mean()) if index_on.any() else np.nan}


def size_exponent(df: pd.DataFrame, value: str, levels=("shape", "cpg"), radius: str = "radius_m",
                  level: float = 0.95) -> dict:
    """b of value ∝ r^b, by least squares on log value = a_level + b log r (one intercept per level),
    with its ``level`` t interval. Rows with a value ≤ 0 or NaN are left out. -> {b, low, high, n}."""
    d = df[np.isfinite(df[value]) & (df[value] > 0)]
    x = np.log(d[radius].to_numpy(dtype=float))
    y = np.log(d[value].to_numpy(dtype=float))
    groups = pd.factorize(pd.MultiIndex.from_frame(d[list(levels)]))[0]
    n, k = len(y), groups.max() + 2 if len(y) else 0
    if n <= k:
        return {"b": np.nan, "low": np.nan, "high": np.nan, "n": n}
    design = np.column_stack([x, np.eye(groups.max() + 1)[groups]])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    sigma2 = resid @ resid / (n - k)
    se = float(np.sqrt(sigma2 * np.linalg.inv(design.T @ design)[0, 0]))
    half = t_quantile(0.5 + level / 2, n - k) * se
    return {"b": float(coef[0]), "low": float(coef[0] - half), "high": float(coef[0] + half), "n": n}


def law_data(runs) -> pd.DataFrame:
    """One row per finished run with a rollout (its last, noise-free one): its keys, final reward, the
    object's radius and law_terms, with μ = object.friction × hand.friction (the engines multiply them)
    and τ_h = object.hinge_friction."""
    rows = []
    finished = runs.runs[runs.runs["finished"] & (runs.runs["n_rollouts"] > 0)]
    for _, info in finished.iterrows():
        ro = runs.rollout(info["run"])
        if ro is None or not len(ro):
            continue
        cfg = runs.config(info["run"])
        radius = float(object_radius(cfg.object))
        mu = float(cfg.object.friction) * float(cfg.hand.friction)
        terms = law_terms(ro, radius, mu, float(cfg.object.hinge_friction))
        keys = ("run", "hand", "object", "shape", "size", "cpg", "seed", *SPLIT_KEYS)
        rows.append({**{k: info[k] for k in keys if k in info},
                     "radius_m": radius, "final_reward": info["final_reward"], **terms})
    return pd.DataFrame(rows)


EXPONENT_VALUES = ("final_reward", "rotation", "strokes", "rotation_per_stroke", "travel_per_stroke",
                   "transmission", "grip", "coast_share")


def exponent_table(law: pd.DataFrame, values=EXPONENT_VALUES) -> pd.DataFrame:
    """b of each value ∝ r^b per engine × hand (size_exponent, a level per shape × CPG), with the
    median of the value at each size beside it. Runs that differ in another split key (e.g. the reward's
    unit: a grid in turns beside one in rad) are never pooled; ``engine`` then names the levels
    ('mujoco, reward in turn')."""
    rows = []
    varying = {k for _, d in law.groupby("hand") for k in varying_split_keys(d)}   # not a hand's own (its thumb)
    keys = ["engine", *(k for k in SPLIT_KEYS if k in varying and k != "engine")]
    for levels, by_hand in split_groups(law, keys):
        engine = split_label(levels, keys)
        for hand, d in by_hand.groupby("hand", sort=False):
            for v in values:
                e = size_exponent(d, v)
                med = d.groupby("size")[v].median()
                rows.append({"engine": engine, "hand": hand, "value": v, **e,
                             **{f"median.{s}": med.get(s, np.nan) for s in ("small", "medium", "large")}})
    return pd.DataFrame(rows)


def paper_exponents() -> pd.DataFrame:
    """b of the paper's final rewards (Tables 3 and 4) ∝ r^b per hand, a level per shape × CPG, the
    radii of conf/object (the paper's sizes)."""
    from . import paper_values
    from cpg_lab.config.compose import compose_config
    paper = paper_values.final_rewards()
    radius = {}
    for shape in ("sphere", "cylinder", "cube"):
        for size in ("small", "medium", "large"):
            cfg = compose_config([f"object={shape}_{size}"])
            radius[shape, size] = float(object_radius(cfg.object))
    paper["radius_m"] = [radius[s, z] for s, z in zip(paper["shape"], paper["size"])]
    return pd.DataFrame([{"engine": "paper", "hand": h, "value": "final_reward", **size_exponent(d, "final_reward")}
                         for h, d in paper.groupby("hand", sort=False)])


def to_markdown(table: pd.DataFrame) -> str:
    rows = []
    for r in table.itertuples():
        meds = [getattr(r, f"median_{s}", np.nan) for s in ("small", "medium", "large")]
        rows.append([r.engine, r.hand, r.value, f"{r.b:+.2f} [{r.low:+.2f}, {r.high:+.2f}]",
                     *("" if not np.isfinite(m) else f"{m:.3g}" for m in meds)])
    return "\n".join(markdown_table(["engine", "hand", "value", "b [95%]", "small", "medium", "large"], rows))


def main(argv=None) -> int:
    import argparse
    from .loading import load_runs
    ap = argparse.ArgumentParser(prog="python -m analysis.size_law", description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="+", help="folders of runs (a grid: every size of each shape × CPG)")
    ap.add_argument("--out", help="write law.csv and exponents.md there")
    args = ap.parse_args(argv)
    law = law_data(load_runs(args.paths, quiet=True))
    table = pd.concat([paper_exponents(), exponent_table(law)], ignore_index=True)
    table.columns = [c.replace(".", "_") for c in table.columns]
    text = to_markdown(table)
    print(text)
    if args.out:
        from pathlib import Path
        Path(args.out).mkdir(parents=True, exist_ok=True)
        law.to_csv(Path(args.out) / "law.csv", index=False)
        (Path(args.out) / "exponents.md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
