"""Reward curves (paper Figs 5, 10, 16, 18): a panel per object, a line per CPG (× learner / hand
scale / opposition where those vary within the hand: ``loading.SPLIT_KEYS``, told apart by line
style). Runs trained across objects are left out (analysis/across_objects.py)."""

from __future__ import annotations

import pandas as pd

from cpg_lab.records import REWARD, TRIAL

from ..keys import SPLIT_KEYS, split_groups, split_label, varying_split_keys
from ..loading import Runs, rows_for_window
from .common import (band_over_seeds, cpg_colour, cpg_label, cpgs_of, finish_grid_panel, grid_legend, hand_label,
                     moving_average, object_grid, plt)


def smoothed_rewards(runs: Runs, window: int = 50, hand=None) -> pd.DataFrame:
    """Per run × trial: the moving average (``window`` trials) of its reward."""
    t = runs.trials
    if hand is not None:
        t = t[t["hand"] == hand]
    parts = []
    for run, g in t.groupby("run", observed=True, sort=False):
        parts.append(pd.DataFrame({
            "run": run, TRIAL: g[TRIAL].to_numpy(),
            "reward_smooth": moving_average(g[REWARD].to_numpy(), rows_for_window(g, window))}))
    if not parts:
        return pd.DataFrame(columns=["run", TRIAL, "reward_smooth"])
    out = pd.concat(parts, ignore_index=True)
    keys = runs.runs[["run", "hand", "object", "shape", "size", "cpg", *SPLIT_KEYS, "seed", "finished",
                      "curriculum"]]
    return out.merge(keys, on="run", how="left")


def reward_curve_data(runs: Runs, hand, window: int = 50, band: str = "std") -> pd.DataFrame:
    """One row per (object, CPG, trial): mean over seeds of the smoothed reward, band lo/hi.

    band: 'std' (mean ± std over seeds) or 'minmax'. Every run's trials count, finished or not
    (an unfinished run adds its trials so far; ``n_seeds`` says how many seeds a point averages).
    """
    if band not in ("std", "minmax"):
        raise ValueError("band must be 'std' or 'minmax'")
    s = smoothed_rewards(runs, window, hand)
    s = s[~s["curriculum"].astype(bool)]
    cols = ["hand", "object", "size", "shape", "cpg", *SPLIT_KEYS, TRIAL, "mean", "lo", "hi", "n_seeds"]
    if s.empty:
        return pd.DataFrame(columns=cols)
    a = band_over_seeds(s, ["object", "size", "shape", "cpg", *SPLIT_KEYS, TRIAL], "reward_smooth", band)
    a["hand"] = hand
    return a[cols]


def plot_reward_curves(data: pd.DataFrame, hand, window: int = 50, band: str = "std", runs_df=None):
    """3×3 grid (rows sizes small/medium/large, columns shapes sphere/cylinder/cube)."""
    sizes, shapes = object_grid(runs_df if runs_df is not None else data)
    fig, axes = plt.subplots(len(sizes), len(shapes), figsize=(4.0 * len(shapes), 2.8 * len(sizes)),
                             sharex=True, sharey=True, squeeze=False)
    cpgs = cpgs_of(data) if len(data) else []
    keys = varying_split_keys(data)     # e.g. learner: a line style per level
    levels = [lv for lv, _g in split_groups(data[keys].drop_duplicates())] if keys else [{}]
    styles = ("-", "--", ":", "-.")
    for r, size in enumerate(sizes):
        for c, shape in enumerate(shapes):
            ax = axes[r][c]
            ax.set_title(f"{size} {shape}")
            d = data[(data["size"] == size) & (data["shape"] == shape)]
            for cpg in cpgs:
                for k, lv in enumerate(levels):
                    e = d[d["cpg"] == cpg]
                    for key, v in lv.items():
                        e = e[(e[key] == v) | (e[key].isna() & pd.isna(v))]
                    if e.empty:
                        continue
                    col = cpg_colour(cpg)
                    label = cpg_label(cpg) + (f" · {split_label(lv, keys)}" if keys else "")
                    ax.fill_between(e[TRIAL], e["lo"], e["hi"], color=col, alpha=0.2, linewidth=0)
                    ax.plot(e[TRIAL], e["mean"], color=col, label=label, lw=1.2,
                            ls=styles[k % len(styles)])
            finish_grid_panel(ax, d.empty, bottom=r == len(sizes) - 1, left=c == 0)
    grid_legend(fig, axes)
    band_txt = "± std" if band == "std" else "min–max"
    fig.suptitle(f"Reward during learning — {hand_label(hand)} "
                 f"(mean over seeds, band {band_txt}, moving average {window} trials)", x=0.02,
                 ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
