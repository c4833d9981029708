"""Learning across objects drawn (analysis/across_objects.py computes): the held-out object's noise-free
reward beside per-object training, and every object's evaluations over trials."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from cpg_lab.records import TRIAL

from ..across_objects import ACROSS, PER_OBJECT, TRAINED_MEAN, same_value
from ..keys import SPLIT_KEYS, cpg_sort_key, split_groups, split_label
from .common import cpg_label, hand_label, plt


def _panels(df: pd.DataFrame) -> list[tuple[dict, str]]:
    """(levels {cpg, learner, hand_scale, opposition}, title) per panel."""
    vary = [k for k in SPLIT_KEYS if df[k].nunique(dropna=False) > 1]
    out = []
    for cpg in sorted(df["cpg"].unique(), key=cpg_sort_key):
        for lv, _g in split_groups(df[df["cpg"] == cpg][list(SPLIT_KEYS)].drop_duplicates()):
            title = cpg_label(cpg) + (f" · {split_label(lv, vary)}" if vary else "")
            out.append(({"cpg": cpg, **lv}, title))
    return out


def _where(df: pd.DataFrame, lv: dict) -> pd.DataFrame:
    for k, v in lv.items():
        df = df[df[k].map(lambda x, v=v: same_value(x, v))]
    return df


def plot_held_out(summary: pd.DataFrame, hand, table: pd.DataFrame | None = None):
    """Bars: x = held-out object, one bar 'trained across objects' (its noise-free reward on the
    held-out object) and one 'per-object training' (the matched runs' noise-free final reward),
    mean ± std over seeds; the seeds' own values as dots (from ``table``). A panel per CPG ×
    learner (× scale × opposition)."""
    s = summary[summary["hand"] == hand]
    panels = _panels(s) if len(s) else [({}, "")]
    width = max(7.0, 1.3 + 1.9 * max(s["held_out"].nunique(), 1) * len(panels))
    fig, axes = plt.subplots(1, len(panels), figsize=(width, 3.8), squeeze=False, sharey=True)
    colours = {ACROSS: "tab:purple", PER_OBJECT: "tab:gray"}
    for ax, (lv, title) in zip(axes[0], panels):
        d = _where(s, lv) if lv else s
        objs = list(dict.fromkeys(d["held_out"]))
        x = np.arange(len(objs))
        for k, (label, col, std, tcol) in enumerate(
                ((ACROSS, "held_out_mean", "held_out_std", "held_out_reward_eval"),
                 (PER_OBJECT, "per_object_mean", "per_object_std", "per_object_reward_eval"))):
            e = d.set_index("held_out").reindex(objs)
            m = e[col].to_numpy(float)
            err = np.nan_to_num(e[std].to_numpy(float))
            xs = x + (k - 0.5) * 0.38
            ax.bar(xs, np.nan_to_num(m), width=0.36, yerr=err, capsize=3, color=colours[label],
                   alpha=0.75, label=label)
            for i, o in enumerate(objs):
                if not np.isfinite(m[i]):
                    ax.text(xs[i], 0, "none", ha="center", va="bottom", fontsize=7, color="0.4",
                            rotation=90)
                if table is not None:
                    t = _where(table[(table["hand"] == hand) & table["finished"]], lv) if lv else table
                    v = t.loc[t["held_out"] == o, tcol].dropna().to_numpy(float)
                    ax.plot(np.full(len(v), xs[i]), v, "o", ms=3.5, color="k", alpha=0.7,
                            label="seeds" if (i == 0 and k == 0) else None)
        ax.set_xticks(x, objs, rotation=15)
        ax.set_xlabel("held-out object")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0][0].set_ylabel("noise-free reward at the end (rad)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper right", bbox_to_anchor=(0.995, 0.93), ncol=len(labels),
                   frameon=False, fontsize=8)
    fig.suptitle(f"Held-out object — {hand_label(hand)} (noise-free reward at the last trial; "
                 f"mean ± std over seeds)", x=0.02, y=0.99, ha="left", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.86))
    return fig


def plot_eval_curves(data: pd.DataFrame, hand, band: str = "std"):
    """A panel per held-out object × CPG × learner (...): each object's noise-free reward over
    trials (mean over seeds), the held-out object thick black with its band, the trained objects
    thin, their mean dashed."""
    d = data[data["hand"] == hand]
    panels = []
    for lv, title in (_panels(d) if len(d) else []):
        for held in sorted(_where(d, lv)["held_out"].dropna().unique()):
            panels.append(({**lv, "held_out": held}, f"held out: {held} · {title}"))
    n = max(len(panels), 1)
    nc = min(n, 3)
    nr = math.ceil(n / nc)
    fig, axes = plt.subplots(nr, nc, figsize=(4.6 * nc, 3.3 * nr), squeeze=False, sharey=True)
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    objects = sorted(o for o in d["series"].unique() if o != TRAINED_MEAN)
    for ax, (lv, title) in zip(axes.flat, panels):
        e = _where(d, lv)
        for series in [*objects, TRAINED_MEAN]:
            s = e[e["series"] == series]
            if s.empty:
                continue
            if series == lv["held_out"]:
                ax.fill_between(s[TRIAL], s["lo"], s["hi"], color="k", alpha=0.15, linewidth=0)
                ax.plot(s[TRIAL], s["mean"], color="k", lw=2.4, marker="o", ms=3,
                        label=f"{series} (held out)", zorder=5)
            elif series == TRAINED_MEAN:
                ax.plot(s[TRIAL], s["mean"], color="tab:purple", lw=1.8, ls="--", label=series, zorder=4)
            else:
                ax.plot(s[TRIAL], s["mean"], color=palette[objects.index(series) % len(palette)],
                        lw=0.9, alpha=0.7, label=series)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("trial")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    for ax in axes.flat[len(panels):]:
        ax.set_axis_off()
    for row in axes:
        row[0].set_ylabel("noise-free reward (rad)")
    band_txt = "± std" if band == "std" else "min–max"
    fig.suptitle(f"Learning across objects — {hand_label(hand)} (noise-free evaluations, mean over "
                 f"seeds; held-out object in black, band {band_txt})", x=0.02, ha="left", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
