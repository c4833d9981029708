"""What the analysis selects and names, without drawing: labels, the paper's order of hands, objects
and CPGs, the representative run of a cell, and the small computations (moving averages, bands over
seeds) that the tables, the claims and the figures share. figures/ draws; this module never imports
matplotlib."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cpg_lab.names import HAND_LABELS, cpg_label, hand_label  # noqa: F401 - the figures' labels

from .keys import CPG_ORDER, SHAPES, SIZES, cpg_key, cpg_sort_key, hand_order  # noqa: F401 - hand_order for figures
from .loading import Runs
from .paper_values import PAPER_FIGURES, paper_hand


DETAIL_KINDS = ("contacts", "fingertips", "joints", "gates")     # the per-object figures
DETAILS = ("all", "paper", "none")


def ordered(values, canonical) -> list:
    """Canonical values first (in order), then any others sorted."""
    vals = list(dict.fromkeys(values))
    return [v for v in canonical if v in vals] + sorted(v for v in vals if v not in canonical)


def object_grid(runs_df: pd.DataFrame) -> tuple[list[str], list[str]]:
    """Rows (sizes) and columns (shapes): always the paper's 3×3, plus any other sizes/shapes."""
    sizes = ordered(list(SIZES) + list(runs_df["size"].unique()), SIZES)
    shapes = ordered(list(SHAPES) + list(runs_df["shape"].unique()), SHAPES)
    return sizes, shapes


def cpgs_of(df: pd.DataFrame) -> list[str]:
    return sorted(df["cpg"].unique(), key=cpg_sort_key)


def objects_of(runs_df: pd.DataFrame) -> list[tuple[str, str, str]]:
    """(object, size, shape) in paper order: size rows, shape columns."""
    sizes, shapes = object_grid(runs_df)
    objs = runs_df[["object", "size", "shape"]].drop_duplicates()
    objs = objs.assign(_r=objs["size"].map(sizes.index), _c=objs["shape"].map(shapes.index))
    objs = objs.sort_values(["_r", "_c", "object"])
    return list(objs[["object", "size", "shape"]].itertuples(index=False, name=None))


def details_level(details) -> str:
    """One of DETAILS from a ``details`` argument: True / False as "all" / "none"; anything else a
    ValueError naming the choices."""
    which = ("all" if details else "none") if isinstance(details, bool) else details
    if which not in DETAILS:
        raise ValueError(f"details must be one of {', '.join(DETAILS)} (or True / False), not {details!r}")
    return which


def detail_figures(runs_df: pd.DataFrame, hand, which="all") -> list[tuple[str, str, tuple[int, ...]]]:
    """The per-object figures to draw for ``hand``: (kind, object, numbers of the paper's figures it
    redraws), kind in DETAIL_KINDS. ``which``: "all" — every object run, every kind; "paper" — the
    paper's Figs 6–9 and 11–18 whose object was run (if none was, every kind of the hand's first object,
    so that a folder without the paper's objects still shows one); "none" — nothing (True / False:
    "all" / "none")."""
    which = details_level(which)
    objs = [o for o, _, _ in objects_of(runs_df[runs_df["hand"] == hand])]
    paper = [f for f in PAPER_FIGURES if f.hand == paper_hand(hand) and f.kind in DETAIL_KINDS]
    numbers = {}
    for f in paper:
        numbers.setdefault((f.kind, f.object), []).append(f.number)
    if which == "none" or not objs:
        return []
    if which == "all" or not any(o in objs for _k, o in numbers):
        pairs = [(k, o) for o in (objs if which == "all" else objs[:1]) for k in DETAIL_KINDS]
    else:
        pairs = [(k, o) for k, o in numbers if o in objs]
    return [(k, o, tuple(numbers.get((k, o), ()))) for k, o in pairs]


def slug(*parts) -> str:
    s = "_".join(str(p) for p in parts if p is not None and str(p) != "")
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in s)


def pick_runs(runs: Runs, hand, obj, pick="median", need_rollout=True) -> pd.DataFrame:
    """One representative run per CPG for (hand, object).

    pick: 'median' (the seed whose final reward is nearest the median over seeds), 'best',
    or an int seed. Finished runs are preferred; unfinished ones are used only if no finished run
    of that CPG exists.
    """
    df = runs.runs[(runs.runs["hand"] == hand) & (runs.runs["object"] == obj)]
    if need_rollout:
        df = df[df["n_rollouts"] > 0]
    chosen = []
    for cpg in cpgs_of(df) if len(df) else []:
        g = df[df["cpg"] == cpg]
        if g["finished"].any():
            g = g[g["finished"]]
        if isinstance(pick, (int, np.integer)) and not isinstance(pick, bool):
            g2 = g[g["seed"] == pick]
            g = g2 if len(g2) else g
            chosen.append(g.iloc[0])
        elif pick == "best":
            chosen.append(g.loc[g["final_reward"].idxmax()] if g["final_reward"].notna().any() else g.iloc[0])
        else:
            fr = g["final_reward"]
            if fr.notna().any():
                med = fr.median()
                chosen.append(g.loc[(fr - med).abs().idxmin()])
            else:
                chosen.append(g.iloc[0])
    return pd.DataFrame(chosen).reset_index(drop=True) if chosen else df.iloc[:0]


def out_vector_cell(runs: Runs, hand=None, cpg=None) -> tuple:
    """(hand, cpg, runs with a rollout) of the cell the paper's Table 5 is read from: the DLR hand (else
    the first hand), its spheres (else all its objects), CPG-H (else the first CPG) — ``hand`` and
    ``cpg`` as given when they are. No run with a rollout: (hand, cpg, an empty frame)."""
    r = runs.runs[runs.runs["n_rollouts"] > 0]
    if not len(r):
        return hand, cpg, r
    if hand is None:
        hand = next((h for h in r["hand"].unique() if paper_hand(h) == "dlr"), runs.hands[0])
    r = r[r["hand"] == hand]
    spheres = r[r["shape"] == "sphere"]
    r = spheres if len(spheres) else r
    if cpg is None:
        keys = {cpg_key(c): c for c in r["cpg"].unique()}
        cpg = keys.get("H", cpgs_of(r)[0] if len(r) else None)
    return hand, cpg, r[r["cpg"] == cpg]


def animated_run(runs: Runs, hand, obj, pick="median") -> str | None:
    """The run whose rollout stands for a hand × object cell in an animation: of the CPG with the
    highest mean final reward over its finished seeds there, the run ``pick`` chooses (pick_runs);
    None without a rollout."""
    chosen = pick_runs(runs, hand, obj, pick)
    if not len(chosen):
        return None
    df = runs.runs[(runs.runs["hand"] == hand) & (runs.runs["object"] == obj) & runs.runs["finished"]]
    means = df[df["cpg"].isin(chosen["cpg"])].groupby("cpg")["final_reward"].mean().dropna()
    best = chosen[chosen["cpg"] == means.idxmax()] if len(means) else chosen
    return str(best["run"].iloc[0])


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average; the first window-1 points average what exists so far."""
    x = np.asarray(x, dtype=float)
    if window <= 1 or len(x) == 0:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    w = min(window, len(x))
    out[:w] = c[1:w + 1] / np.arange(1, w + 1)
    out[w:] = (c[w + 1:] - c[1:len(x) - w + 1]) / w
    return out


def band_over_seeds(frame: pd.DataFrame, keys: list[str], value: str, band: str = "std") -> pd.DataFrame:
    """Per group of `keys`: mean of `value` over seeds, a band (lo, hi) of ± std or min–max, n_seeds."""
    a = frame.groupby(keys, sort=True, dropna=False)[value].agg(
        ["mean", "std", "min", "max", "count"]).reset_index()
    if band == "std":
        sd = a["std"].fillna(0.0)
        a["lo"], a["hi"] = a["mean"] - sd, a["mean"] + sd
    else:
        a["lo"], a["hi"] = a["min"], a["max"]
    return a.rename(columns={"count": "n_seeds"})


