"""Size × thumb-opposition factorial (docs/analysis.md): the paper's two hands differ in size *and* in
thumb opposition at once; a 2 × 2 factorial on one hand (``hand.scale`` × ``hand.thumb.opposition``,
conf/experiment/opposition_vs_size.yaml) separates the two.

    t = factorial_table(runs)        # tidy: cells (n, mean, std, 95% CI) + effects (95% CI)
    fig = analysis.figures.factorial.plot_interaction(t)   # x = size, a line per opposition level
    verdict(t)                       # "size, not opposition", ...: the pooled intervals' answer

Statistics (docs/analysis.md, "Size × opposition factorial"):

- A run's value is its **final reward** (mean reward over the last 5% of its trials, computed by
  the loader, ``runs.runs.final_reward`` — the same number the final-reward tables use); only
  finished runs enter (unfinished ones are counted in ``n_unfinished``).
- A **block** is hand × object × CPG. Per block and factor cell: n, mean, sample std (ddof 1),
  standard error s/√n and a Student-t 95% CI of the mean (df n − 1).
- **Effects** per block (2 × 2 only; level 0 / level 1 of each factor, see ``factor_levels``):
  main effect of A = mean over B of (A1 − A0), main effect of B likewise, interaction
  = (A1B1 − A1B0) − (A0B1 − A0B0). Each is a linear contrast Σ cᵢ·meanᵢ of independent cell means,
  se = √(Σ cᵢ² sᵢ²/nᵢ); the 95% CI is **Welch**: t quantile at the Welch–Satterthwaite df
  (Σ cᵢ² sᵢ²/nᵢ)² / Σ (cᵢ² sᵢ²/nᵢ)² / (nᵢ − 1) (``statistics.contrast``). Deterministic (no
  resampling); needs n ≥ 2 per cell.
- **Pooled** rows (object = cpg = "all", per hand): the same contrasts with weights 1/K over the
  K complete blocks (every cell with a finished run), i.e. the unweighted mean over objects × CPGs
  of the block's cell means / effects, with the same Welch CI.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .keys import cpg_sort_key
from .loading import Runs
from .selection import hand_order
from .statistics import contrast

FACTORS = ("hand_scale", "opposition")
POOLED = "all"
DLR_OVER_ICUB = 1.62      # the DLR/HIT II hand's size relative to the iCub's (hand.scale=1.62)
LEVEL_ORDER = {"opposition": ("active", "fixed")}   # level 0 = the iCub's own thumb
FACTOR_NAMES = {"hand_scale": "size", "opposition": "opposition"}
COLUMNS = ["kind", "hand", "object", "cpg", "effect", "contrast", "n", "n_unfinished", "mean",
           "std", "se", "df", "ci_lo", "ci_hi", "seeds", "n_blocks"]


# --- levels and labels ------------------------------------------------------------------------

def factor_levels(values, factor: str) -> list:
    """Levels in their fixed order: numbers ascending; opposition active, fixed; others sorted."""
    vals = [v for v in dict.fromkeys(values) if not (isinstance(v, float) and math.isnan(v))
            and v is not None]
    order = LEVEL_ORDER.get(factor)
    if order:
        return [v for v in order if v in vals] + sorted((v for v in vals if v not in order), key=str)
    try:
        return sorted(vals, key=float)
    except (TypeError, ValueError):
        return sorted(vals, key=str)


def _close(a, b) -> bool:
    return abs(float(a) - float(b)) <= 1e-3 * max(abs(float(b)), 1e-9)


def scale_label(scale, hand="icub") -> str:
    """'iCub size' / 'DLR size' from ``hand.scale`` (relative to ``hand``'s own model); else
    'scale ×S'."""
    try:
        s = float(scale)
    except (TypeError, ValueError):
        return str(scale)
    own = "dlr" if "dlr" in str(hand).lower() else ("icub" if "icub" in str(hand).lower() else None)
    if own == "icub":
        named = {1.0: "iCub size", DLR_OVER_ICUB: "DLR size"}
    elif own == "dlr":
        named = {1.0: "DLR size", 1.0 / DLR_OVER_ICUB: "iCub size"}
    else:
        named = {}
    for k, lab in named.items():
        if _close(s, k):
            return lab
    return f"scale ×{s:g}"


def level_label(factor: str, value, hand="icub") -> str:
    if factor == "hand_scale":
        return scale_label(value, hand)
    if factor == "opposition":
        return f"opposition {value}"
    return f"{factor}={value}"


def _contrast_text(factor: str, lv: list, hand) -> str:
    return f"{level_label(factor, lv[1], hand)} − {level_label(factor, lv[0], hand)}"


# --- the table --------------------------------------------------------------------------------

def factorial_table(runs, factors=FACTORS, level: float = 0.95) -> pd.DataFrame:
    """Tidy frame, one row per hand × object × CPG × factor cell (``kind='cell'``) and per
    hand × object × CPG × effect (``kind='effect'``: each factor's main effect and the
    interaction, 2 × 2 only), plus pooled rows (object = cpg = 'all').

    ``runs``: an ``analysis.Runs`` or its ``runs`` frame. Columns: ``COLUMNS`` with the two factor
    columns after ``cpg`` (cell rows: the levels; effect rows: NaN). ``effect``: for cells the
    cell's name, for effects the factor (or 'A:B' for the interaction); ``contrast`` says which
    level minus which.
    """
    fa, fb = factors
    r = runs.runs if isinstance(runs, Runs) else runs
    cols = COLUMNS[:4] + [fa, fb] + COLUMNS[4:]
    if r.empty:
        return pd.DataFrame(columns=cols)
    rows = []
    for hand in sorted(r["hand"].unique(), key=hand_order):
        h = r[r["hand"] == hand]
        la, lb = factor_levels(h[fa], fa), factor_levels(h[fb], fb)
        cells = [(a, b) for a in la for b in lb]
        is22 = len(la) == 2 and len(lb) == 2
        blocks = []
        objs = list(dict.fromkeys(h["object"]))
        for obj in objs:
            for cpg in sorted(h.loc[h["object"] == obj, "cpg"].unique(), key=cpg_sort_key):
                g = h[(h["object"] == obj) & (h["cpg"] == cpg)]
                stats = {}
                for a, b in cells:
                    e = g[(g[fa] == a) & (g[fb] == b)]
                    fin = e[e["finished"]]
                    vals = fin["final_reward"].to_numpy(dtype=float)
                    n = len(vals)
                    mean = float(np.mean(vals)) if n else np.nan
                    std = float(np.std(vals, ddof=1)) if n > 1 else np.nan
                    ci = contrast([1.0], [mean], [std], [n], level)
                    stats[(a, b)] = (mean, std, n)
                    rows.append({
                        "kind": "cell", "hand": hand, "object": obj, "cpg": cpg, fa: a, fb: b,
                        "effect": f"{fa}={a}, {fb}={b}", "contrast": "",
                        "n": n, "n_unfinished": int((~e["finished"]).sum()),
                        "std": std, **ci,
                        "seeds": " ".join(str(s) for s in sorted(fin["seed"].dropna().tolist())),
                        "n_blocks": 1})
                blocks.append(((obj, cpg), stats, g))
                if is22:
                    rows += _effect_rows(hand, obj, cpg, [stats], la, lb, fa, fb, level,
                                         n_unf=int((~g["finished"]).sum()))
        # pooled over objects × CPGs: the complete blocks, equal weights
        complete = [st for _k, st, _g in blocks if all(st[c][2] >= 1 for c in cells)]
        n_unf = int((~h["finished"]).sum())
        unf_cell = {c: int((~h.loc[(h[fa] == c[0]) & (h[fb] == c[1]), "finished"]).sum())
                    for c in cells}
        k = len(complete)
        for a, b in cells:
            m = [st[(a, b)][0] for st in complete]
            s = [st[(a, b)][1] for st in complete]
            n = [st[(a, b)][2] for st in complete]
            ci = (contrast(np.full(k, 1.0 / k), m, s, n, level) if k
                  else contrast([1.0], [np.nan], [np.nan], [0], level))
            rows.append({"kind": "cell", "hand": hand, "object": POOLED, "cpg": POOLED, fa: a, fb: b,
                         "effect": f"{fa}={a}, {fb}={b}", "contrast": "mean over blocks",
                         "n": int(sum(n)), "n_unfinished": unf_cell[(a, b)], "std": np.nan, **ci,
                         "seeds": "", "n_blocks": k})
        if is22:
            rows += _effect_rows(hand, POOLED, POOLED, complete, la, lb, fa, fb, level, n_unf=n_unf)
    t = pd.DataFrame(rows)
    t = t.reindex(columns=cols)
    for c in ("n", "n_unfinished", "n_blocks"):
        t[c] = t[c].astype(int)
    return t


def _effect_rows(hand, obj, cpg, blocks, la, lb, fa, fb, level, n_unf) -> list[dict]:
    """Main effects and interaction over ``blocks`` (list of {(a, b): (mean, std, n)}), each
    block weighted 1/K."""
    (a0, a1), (b0, b1) = la, lb
    base = {(a0, b0): 0, (a0, b1): 1, (a1, b0): 2, (a1, b1): 3}
    coefs = {  # cells in order a0b0, a0b1, a1b0, a1b1
        fa: ([-0.5, -0.5, 0.5, 0.5],
             _contrast_text(fa, la, hand) + f" (mean over {FACTOR_NAMES.get(fb, fb)})"),
        fb: ([-0.5, 0.5, -0.5, 0.5],
             _contrast_text(fb, lb, hand) + f" (mean over {FACTOR_NAMES.get(fa, fa)})"),
        f"{fa}:{fb}": ([1.0, -1.0, -1.0, 1.0],
                       f"({level_label(fa, a1, hand)}: {b1} − {b0}) − "
                       f"({level_label(fa, a0, hand)}: {b1} − {b0})"),
    }
    k = len(blocks)
    rows = []
    for name, (c4, text) in coefs.items():
        if k:
            c, m, s, n = [], [], [], []
            for st in blocks:
                for cell, i in base.items():
                    c.append(c4[i] / k)
                    m.append(st[cell][0])
                    s.append(st[cell][1])
                    n.append(st[cell][2])
            ci = contrast(c, m, s, n, level)
            n_tot = int(sum(n))
        else:
            ci, n_tot = contrast([1.0], [np.nan], [np.nan], [0], level), 0
        rows.append({"kind": "effect", "hand": hand, "object": obj, "cpg": cpg, fa: np.nan,
                     fb: np.nan, "effect": name, "contrast": text, "n": n_tot,
                     "n_unfinished": n_unf, "std": np.nan, **ci, "seeds": "", "n_blocks": k})
    return rows


def factorial_hands(runs, factors=FACTORS) -> list:
    """Hands whose loaded runs take at least two levels of each factor (where draw_all draws)."""
    r = runs.runs if isinstance(runs, Runs) else runs
    out = []
    for hand, h in r.groupby("hand", sort=False):
        if all(f in h.columns and len(factor_levels(h[f], f)) >= 2 for f in factors):
            out.append(hand)
    return sorted(out, key=hand_order)


def _excludes_zero(e) -> bool:
    return bool(e["ci_hi"] < 0 or e["ci_lo"] > 0)


def verdict(table: pd.DataFrame, hand="icub") -> str | None:
    """The factorial's answer for ``hand``, by the rule fixed before the calibrated factorial ran
    (docs/reproduction.md, "Beyond the paper", §1), on the pooled main effects' 95% Welch intervals:
    "size, not opposition" where size's interval lies below 0 (the DLR's size worse) and
    opposition's contains 0; "opposition, not size" where opposition's excludes 0 and size's
    contains it; "both" where neither contains 0; "neither" where both do. An interval above 0 (the
    bigger hand, or the fixed thumb, better) is named as such. None without the two pooled main
    effects (not the 2 × 2 of ``FACTORS``, or no complete block)."""
    fa, fb = FACTORS
    eff = table[(table["kind"] == "effect") & (table["hand"] == hand) & (table["object"] == POOLED)]
    eff = eff.set_index("effect")
    if not {fa, fb} <= set(eff.index) or not np.isfinite(eff.loc[[fa, fb], "ci_lo"]).all():
        return None
    size, opposition = eff.loc[fa], eff.loc[fb]
    words = {(True, False): "size, not opposition", (False, True): "opposition, not size",
             (True, True): "both", (False, False): "neither"}
    out = words[(_excludes_zero(size), _excludes_zero(opposition))]
    better = [what for e, what in ((size, "the DLR's size"), (opposition, "the fixed thumb"))
              if e["ci_lo"] > 0]
    return out + (f" ({' and '.join(better)} better)" if better else "")


# --- files ------------------------------------------------------------------------------------

def factors_of(table: pd.DataFrame) -> tuple[str, str]:
    """The two factor columns of a factorial_table (after ``cpg``)."""
    i = list(table.columns).index("cpg")
    return table.columns[i + 1], table.columns[i + 2]
