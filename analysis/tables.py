"""Final-reward tables (paper Tables 3 and 4): per hand × object × CPG, mean ± std over seeds.

A run's final reward is the mean reward over its last 5% of trials (cpg_lab/records.py; computed by the
loader, ``runs.runs.final_reward``). Only finished runs (result.json present) enter the means;
unfinished ones are counted in ``n_unfinished`` and never averaged in. Runs of another learner,
hand scale or thumb opposition (``loading.SPLIT_KEYS``) get rows of their own; runs trained across
objects (``curriculum``) are left out (analysis/across_objects.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import paper_values
from .selection import cpg_label, cpgs_of, hand_label, objects_of
from .keys import SPLIT_KEYS, cpg_key, split_groups, split_label, varying_split_keys
from .loading import Runs
from .markdown import table as markdown_table
from .markdown import write_csv_and_markdown

COLUMNS = ["hand", "object", "size", "shape", "cpg", *SPLIT_KEYS, "mean", "std", "n", "n_unfinished",
           "seeds", "best", "paper", "paper_best"]


def final_reward_table(runs: Runs) -> pd.DataFrame:
    """Tidy table, one row per hand × object × CPG × SPLIT_KEYS levels (those with any run).

    ``best``: the best CPG per hand × object × levels; ``paper``: the paper's value for the hand ×
    object × CPG (actor-critic, the hand's own size and thumb), beside every row."""
    r = runs.runs
    if "curriculum" in r.columns:
        r = r[~r["curriculum"].astype(bool)]
    rows = []
    paper = paper_values.final_rewards()
    paper = paper.assign(cpg=paper["cpg"].map(cpg_key))
    pidx = paper.set_index(["hand", "size", "shape", "cpg"])["final_reward"]
    # The paper's best per object is over all four of its CPGs, whichever of them were run here.
    pmax = paper.groupby(["hand", "size", "shape"])["final_reward"].max()
    for hand in [h for h in runs.hands if (r["hand"] == h).any()]:
        h = r[r["hand"] == hand]
        ph = paper_values.paper_hand(hand)
        for obj, size, shape in objects_of(h):
            o = h[h["object"] == obj]
            for cpg, (levels, g) in [(c, lg) for c in cpgs_of(o) for lg in split_groups(o[o["cpg"] == c])]:
                fin = g[g["finished"]]
                vals = fin["final_reward"].to_numpy(dtype=float)
                key = (ph, size, shape, cpg_key(cpg))
                rows.append({
                    "hand": hand, "object": obj, "size": size, "shape": shape, "cpg": cpg, **levels,
                    "mean": float(np.mean(vals)) if len(vals) else np.nan,
                    "std": float(np.std(vals, ddof=1)) if len(vals) > 1 else np.nan,
                    "n": len(vals), "n_unfinished": int((~g["finished"]).sum()),
                    "seeds": " ".join(str(s) for s in sorted(fin["seed"].dropna().tolist())),
                    "paper": float(pidx[key]) if key in pidx.index else np.nan,
                    "paper_max": float(pmax[key[:3]]) if key[:3] in pmax.index else np.nan,
                })
    t = pd.DataFrame(rows, columns=COLUMNS[:-2] + ["paper", "paper_max"])
    if t.empty:
        return pd.DataFrame(columns=COLUMNS)
    grp = t.groupby(["hand", "object", *SPLIT_KEYS], sort=False, dropna=False)
    t["best"] = t["mean"].notna() & (t["mean"] == grp["mean"].transform("max"))
    t["paper_best"] = t["paper"].notna() & (t["paper"] == t["paper_max"])
    return t[COLUMNS]


def mean_std_label(m, s) -> str:
    if not np.isfinite(m):
        return "—"
    return f"{m:.2f} ± {s:.2f}" if np.isfinite(s) else f"{m:.2f}"


def to_markdown(table: pd.DataFrame) -> str:
    """Per hand (and per learner / scale / opposition where those vary within it): rows objects,
    columns CPGs; 'ours (paper)'; our best per object in bold, the paper's best per object marked *."""
    lines = []
    for hand, hh in table.groupby("hand", sort=False):
        keys = varying_split_keys(hh)
        n_tab = {"icub": "Table 3", "dlr": "Table 4"}.get(paper_values.paper_hand(hand) or "", "")
        for levels, h in (split_groups(hh) if keys else [({}, hh)]):
            lines.append(f"### {hand_label(hand)}" + (f" — {split_label(levels, keys)}" if keys else "")
                         + (f" (paper's {n_tab})" if n_tab else ""))
            lines.append("")
            lines += _markdown_rows(h)
            lines.append("")
    lines.append("Mean ± std over finished seeds of the mean reward over the last 5% of trials (rad); "
                 "**bold**: best CPG per object here; *: the paper's best per object.")
    return "\n".join(lines) + "\n"


def _markdown_rows(h: pd.DataFrame) -> list[str]:
    cpgs = cpgs_of(h)
    rows = []
    for obj, o in h.groupby("object", sort=False):
        row = o.iloc[0]
        cells = []
        for c in cpgs:
            e = o[o["cpg"] == c]
            if e.empty:
                cells.append("")
                continue
            e = e.iloc[0]
            v = mean_std_label(e["mean"], e["std"])
            if e["best"]:
                v = f"**{v}**"
            v += f" (n={e['n']}" + (f", {e['n_unfinished']} unfinished" if e["n_unfinished"] else "") + ")"
            if np.isfinite(e["paper"]):
                v += f" · paper {e['paper']:.2f}" + ("*" if e["paper_best"] else "")
            cells.append(v)
        rows.append([f"{row['size']} {row['shape']}", *cells])
    return markdown_table(["object", *(cpg_label(c) for c in cpgs)], rows)


def write_tables(table: pd.DataFrame, out_dir) -> list[Path]:
    scale = reward_scale(table)
    return [*write_csv_and_markdown(table, out_dir, "final_reward", to_markdown(table)),
            *(write_csv_and_markdown(scale, out_dir, "reward_scale", scale_markdown(scale)) if len(scale) else [])]


SCALE_COLUMNS = ["hand", *SPLIT_KEYS, "cells", "median_ratio", "objects", "best_min", "best_median", "best_max"]


def reward_scale(table: pd.DataFrame) -> pd.DataFrame:
    """Our final rewards over the paper's, per hand × levels: ``median_ratio`` over every hand × object ×
    CPG cell the paper's Tables 3–4 give; ``best_*`` over objects, our best CPG's mean over the paper's
    best CPG's value (whichever CPG each is). A constant ratio is a unit, not physics."""
    t = table[table["paper"].notna() & table["mean"].notna()]
    rows = []
    for key, g in t.groupby(["hand", *SPLIT_KEYS], sort=False, dropna=False):
        best = g[g["best"]].groupby("object")["mean"].max() / g[g["paper_best"]].groupby("object")["paper"].max()
        best = best.dropna()
        rows.append([*key, len(g), float((g["mean"] / g["paper"]).median()), len(best),
                     *((float(best.min()), float(best.median()), float(best.max())) if len(best) else (np.nan,) * 3)])
    return pd.DataFrame(rows, columns=SCALE_COLUMNS)


def scale_markdown(scale: pd.DataFrame) -> str:
    keys = [k for k in SPLIT_KEYS if scale.groupby("hand")[k].nunique(dropna=False).max() > 1]   # within a hand
    head = ["hand", *(["levels"] if keys else []), "cells", "ours / paper, median",
            "objects", "best CPG's, ours / paper's: median (lowest–highest)"]
    body = [[hand_label(r["hand"]), *([split_label(r, keys)] if keys else []), str(r["cells"]),
             f"{r['median_ratio']:.2f}", str(r["objects"]),
             f"{r['best_median']:.2f} ({r['best_min']:.2f}–{r['best_max']:.2f})"] for r in scale.to_dict("records")]
    return ("Our final rewards over the paper's Tables 3–4, per hand: the median over the cells, and our best "
            "CPG's over the paper's best per object.\n\n" + "\n".join(markdown_table(head, body)) + "\n")
