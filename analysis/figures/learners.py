"""Learner comparison (docs/analysis.md): the same 3×3 object grid as the reward curves, a line per learner
(× CPG, × hand scale / opposition where those vary), mean over seeds with a band, at equal trial
counts; and ``learners.csv``, the final rewards at those trial counts.

    d = learner_curve_data(runs, "icub", window=50)      # what plot_learner_curves draws
    t = learner_table(runs)                              # learners.csv
    fig = plot_learner_curves(d, "icub", 50)

- Drawn for a hand only when its (ordinary, per-object) runs hold more than one learner
  (``learner_hands``); runs trained across objects are left out.
- **Equal trials**: the runs compared are those of one hand × object × CPG × hand scale × opposition
  (every learner, every seed): all are cut to the shortest of them, so each learner's line and final
  reward cover the same trials and every point averages every seed. Only finished runs enter (an
  interrupted run would cut the rest); ``trials`` in the data says where the group was cut.
- **Encoding**: colour = learner (the figure's subject; fixed colours for the three learners);
  line style = CPG (S dotted, M dash-dot, C dashed, H solid) when several CPGs are loaded, else the
  hand scale / opposition level where those vary; the label spells out every part.
- **learners.csv**: ``tables.final_reward_table`` (one row per hand × object × CPG × learner × scale ×
  opposition; mean, std, n over finished seeds) on each run's final reward recomputed over the
  group's first ``trials`` trials (``loading.final_reward``: the mean of their last final_fraction); with equal
  run lengths it is the ordinary final reward.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from cpg_lab.records import REWARD, TRIAL

from .. import tables
from ..keys import SPLIT_KEYS, cpg_key, cpg_sort_key, split_groups, split_label
from ..loading import Runs, final_reward, trials_per_row
from .common import (band_over_seeds, cpg_label, finish_grid_panel, grid_legend, hand_label, object_grid, plt,
                     save, slug)
from .rewards import smoothed_rewards

LEARNER_COLOURS = {"actor_critic": "tab:red", "cma_es": "tab:blue", "random_search": "0.45"}
CPG_STYLES = {"S": ":", "M": "-.", "C": "--", "H": "-"}
STYLES = ("-", "--", ":", "-.")
OTHER_KEYS = [k for k in SPLIT_KEYS if k != "learner"]   # scale, opposition, …: kept apart
GROUP = ["hand", "object", "cpg", *OTHER_KEYS]   # compared at equal trials
CSV_COLUMNS = ["hand", "object", "size", "shape", "cpg", *SPLIT_KEYS, "trials", "mean", "std", "n",
               "n_unfinished", "seeds", "best"]


def learner_colour(name) -> str:
    if name in LEARNER_COLOURS:
        return LEARNER_COLOURS[name]
    palette = [c for c in plt.rcParams["axes.prop_cycle"].by_key()["color"]
               if c not in LEARNER_COLOURS.values()]
    return palette[sum(map(ord, str(name))) % len(palette)]


def _ordinary(runs_df: pd.DataFrame) -> pd.DataFrame:
    if "curriculum" in runs_df.columns:
        return runs_df[~runs_df["curriculum"].astype(bool)]
    return runs_df


def learner_hands(runs: Runs) -> list:
    """Hands whose per-object runs hold more than one learner."""
    r = _ordinary(runs.runs)
    return [h for h in runs.hands if r.loc[r["hand"] == h, "learner"].nunique() > 1]


def equal_trials(runs: Runs, hand=None) -> pd.DataFrame:
    """Per finished per-object run: ``trials`` = the fewest trials of any finished run in its
    group (hand × object × CPG × scale × opposition)."""
    r = _ordinary(runs.runs)
    r = r[r["finished"]]
    if hand is not None:
        r = r[r["hand"] == hand]
    r = r.assign(trials=r.groupby(GROUP, dropna=False)["n_trials"].transform("min"))
    return r[["run", *GROUP, "learner", "seed", "n_trials", "trials"]]


def learner_curve_data(runs: Runs, hand, window: int = 50, band: str = "std") -> pd.DataFrame:
    """One row per (object, CPG, learner, scale, opposition, trial) up to the group's equal trial
    count: mean over finished seeds of the smoothed reward (trailing moving average, so cutting
    before or after smoothing is the same), band lo/hi (± std or min–max), ``n_seeds``, ``trials``."""
    if band not in ("std", "minmax"):
        raise ValueError("band must be 'std' or 'minmax'")
    cols = ["hand", "object", "size", "shape", "cpg", *SPLIT_KEYS, "trials", TRIAL, "mean", "lo",
            "hi", "n_seeds"]
    eq = equal_trials(runs, hand)
    s = smoothed_rewards(runs, window, hand)
    s = s.merge(eq[["run", "trials"]], on="run", how="inner")
    s = s[s[TRIAL] < s["trials"]]
    if s.empty:
        return pd.DataFrame(columns=cols)
    keys = ["object", "size", "shape", "cpg", *SPLIT_KEYS, "trials", TRIAL]
    a = band_over_seeds(s, keys, "reward_smooth", band)
    a["hand"] = hand
    return a[cols]


def learner_table(runs: Runs, hands=None) -> pd.DataFrame:
    """learners.csv: the final-reward table (tables.final_reward_table) of the hands with several
    learners, each finished run's final reward taken over its group's first ``trials`` trials."""
    hands = learner_hands(runs) if hands is None else list(hands)
    r = _ordinary(runs.runs)
    r = r[r["hand"].isin(hands)]
    if r.empty:
        return pd.DataFrame(columns=CSV_COLUMNS)
    eq = equal_trials(runs).set_index("run")["trials"]
    fraction = runs.runs.set_index("run")["final_fraction"]   # each run's own
    cut = {}
    for run, g in runs.trials[runs.trials["run"].isin(eq.index)].groupby("run", observed=True):
        g = g[g[TRIAL] < int(eq[run])]
        cut[run] = final_reward(g[REWARD].to_numpy(dtype=float), float(fraction[run]), trials_per_row(g))
    r = r.assign(final_reward=[cut.get(run, fr) for run, fr in zip(r["run"], r["final_reward"])])
    t = tables.final_reward_table(replace(runs, runs=r, _rollouts=None, _rollout_cache={}))
    tr = equal_trials(runs).groupby(GROUP, dropna=False)["trials"].first()
    t["trials"] = [tr.get(tuple(e[k] for k in GROUP), np.nan) for _, e in t.iterrows()]
    return t[CSV_COLUMNS]


def _levels_of(e: pd.DataFrame, lv: dict) -> pd.DataFrame:
    for key, v in lv.items():
        e = e[(e[key] == v) | (e[key].isna() & pd.isna(v))]
    return e


def line_groups(data: pd.DataFrame) -> list[tuple[dict, str, str, str]]:
    """[(levels {cpg, learner, hand_scale, opposition}, label, colour, line style)] in drawing
    order: colour by learner; style by CPG (several CPGs) and by scale / opposition (where they vary)."""
    if data.empty:
        return []
    cpgs = sorted(data["cpg"].unique(), key=cpg_sort_key)
    other = [k for k in OTHER_KEYS if data[k].nunique(dropna=False) > 1]
    combos = [{"cpg": cpg, **lv} for cpg in cpgs
              for lv, _g in split_groups(data[data["cpg"] == cpg][list(SPLIT_KEYS)].drop_duplicates())]

    def style_key(c):
        return (c["cpg"] if len(cpgs) > 1 else None, *(c[k] for k in other))

    styles: dict = {}
    for c in combos:
        sk = style_key(c)
        if sk not in styles:
            named = len(cpgs) > 1 and not other and cpg_key(c["cpg"]) in CPG_STYLES
            styles[sk] = CPG_STYLES[cpg_key(c["cpg"])] if named else STYLES[len(styles) % len(STYLES)]
    out = []
    for c in combos:
        label = str(c["learner"]) + (f" · {cpg_label(c['cpg'])}" if len(cpgs) > 1 else "")
        if other:
            label += " · " + split_label(c, other)
        out.append((c, label, learner_colour(c["learner"]), styles[style_key(c)]))
    return out


def plot_learner_curves(data: pd.DataFrame, hand, window: int = 50, band: str = "std", runs_df=None):
    """3×3 grid (rows sizes, columns shapes), a line per learner (× CPG ...) up to equal trials."""
    sizes, shapes = object_grid(runs_df if runs_df is not None else data)
    fig, axes = plt.subplots(len(sizes), len(shapes), figsize=(4.0 * len(shapes), 2.8 * len(sizes)),
                             sharex=True, sharey=True, squeeze=False)
    lines = line_groups(data)
    for r, size in enumerate(sizes):
        for c, shape in enumerate(shapes):
            ax = axes[r][c]
            d = data[(data["size"] == size) & (data["shape"] == shape)]
            cut = sorted({int(v) for v in d["trials"].dropna()})
            ax.set_title(f"{size} {shape}" + (f" ({', '.join(map(str, cut))} trials)" if cut else ""),
                         fontsize=9)
            for lv, label, colour, style in lines:
                e = _levels_of(d, lv)
                if e.empty:
                    continue
                ax.fill_between(e[TRIAL], e["lo"], e["hi"], color=colour, alpha=0.15, linewidth=0)
                ax.plot(e[TRIAL], e["mean"], color=colour, ls=style, lw=1.3, label=label)
            finish_grid_panel(ax, d.empty, bottom=r == len(sizes) - 1, left=c == 0)
    n_labels = grid_legend(fig, axes, max_columns=4, bbox_to_anchor=(0.995, 0.96), fontsize=8)
    band_txt = "± std" if band == "std" else "min–max"
    fig.suptitle(f"Learners — {hand_label(hand)} (mean over finished seeds, band {band_txt}, moving "
                 f"average {window}; each object × CPG cut to its shortest run)", x=0.02, y=0.995,
                 ha="left", fontsize=10)
    nrows = math.ceil(n_labels / 4)
    fig.tight_layout(rect=(0, 0, 1, 0.95 - 0.025 * nrows))
    return fig


def draw_learners(runs: Runs, out_dir, window: int = 50, band: str = "std",
                  formats=("png", "pdf")) -> list:
    """What draw_all writes: [(name, files, data)] — nothing unless a hand holds several learners."""
    hands = learner_hands(runs)
    if not hands:
        return []
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    table = learner_table(runs, hands)
    csv = out_dir / "learners.csv"
    table.to_csv(csv, index=False, float_format="%.4f")
    out = [("learners_table", [csv], table)]
    for hand in hands:
        d = learner_curve_data(runs, hand, window, band)
        r = _ordinary(runs.runs)
        fig = plot_learner_curves(d, hand, window, band, r[r["hand"] == hand])
        name = slug("learners", hand)
        out.append((name, save(fig, out_dir, name, formats), d))
    return out
