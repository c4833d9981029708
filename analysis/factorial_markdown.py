"""The size × opposition factorial (analysis/factorial.py) as Markdown: per hand the cells and the
effects with their intervals, and the pooled rule's answer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .factorial import FACTORS, POOLED, factor_levels, factors_of, level_label, verdict
from .markdown import table as markdown_table
from .markdown import write_csv_and_markdown
from .selection import cpg_label, hand_label


def _fmt_ci(e) -> str:
    if not np.isfinite(e["mean"]):
        return "—"
    f = lambda v: f"{round(float(v), 2) + 0.0:.2f}"  # noqa: E731  (no '-0.00')
    ci = f" [{f(e['ci_lo'])}, {f(e['ci_hi'])}]" if np.isfinite(e["ci_lo"]) else ""
    return f"{f(e['mean'])}{ci}"


def to_markdown(table: pd.DataFrame, level: float = 0.95) -> str:
    """Per hand: the cells (object × CPG rows, a column per factor cell) and the effects."""
    fa, fb = factors_of(table)
    lines = []
    for hand, h in table.groupby("hand", sort=False):
        cells = h[h["kind"] == "cell"]
        la, lb = factor_levels(cells[fa], fa), factor_levels(cells[fb], fb)
        combos = [(a, b) for a in la for b in lb]
        blocks = list(dict.fromkeys(zip(h["object"], h["cpg"])))
        name = lambda o, c: ("pooled", "all") if o == POOLED else (o, cpg_label(c))  # noqa: E731
        lines += [f"### {hand_label(hand)} — size × thumb opposition", "",
                  "Final reward per cell: mean [95% CI] (n finished seeds).", ""]
        rows = []
        for o, c in blocks:
            d = cells[(cells["object"] == o) & (cells["cpg"] == c)]
            vals = []
            for a, b in combos:
                e = d[(d[fa] == a) & (d[fb] == b)]
                if e.empty:
                    vals.append("")
                    continue
                e = e.iloc[0]
                unf = e["n_unfinished"]
                vals.append(_fmt_ci(e) + f" (n={e['n']}" + (f", {unf} unfinished" if unf else "")
                            + ")")
            rows.append([*name(o, c), *vals])
        lines += markdown_table(["object", "CPG", *(f"{level_label(fa, a, hand)}, {level_label(fb, b, hand)}"
                                                    for a, b in combos)], rows)
        effs = h[h["kind"] == "effect"]
        if len(effs):
            terms = list(dict.fromkeys(effs["effect"]))
            heads = [effs.loc[effs["effect"] == t, "contrast"].iloc[0] if t != f"{fa}:{fb}"
                     else "interaction" for t in terms]
            lines += ["", "Effects: estimate [95% Welch CI].", ""]
            rows = []
            for o, c in blocks:
                d = effs[(effs["object"] == o) & (effs["cpg"] == c)]
                rows.append([*name(o, c), *(_fmt_ci(d[d["effect"] == t].iloc[0]) if (d["effect"] == t).any() else ""
                                            for t in terms)])
            lines += markdown_table(["object", "CPG", *heads], rows)
            inter = effs.loc[effs["effect"] == f"{fa}:{fb}", "contrast"]
            if len(inter):
                lines += ["", f"interaction = {inter.iloc[0]}."]
            answer = verdict(table, hand) if (fa, fb) == FACTORS else None
            if answer:
                lines += ["", f"Pooled, by the rule of `analysis.factorial.verdict`: **{answer}**."]
        lines.append("")
    lines.append("A run's final reward is the mean reward over its last 5% of trials; finished runs "
                 "only. Cell CI: Student t (df n − 1). Effects: linear contrasts of the cell means "
                 "(main effect = mean over the other factor of level 1 − level 0), 95% CI with "
                 "Welch–Satterthwaite df. Pooled: unweighted mean over the object × CPG blocks "
                 "with every cell run.")
    return "\n".join(lines) + "\n"


def write_factorial(table: pd.DataFrame, out_dir) -> list[Path]:
    return write_csv_and_markdown(table, out_dir, "factorial", to_markdown(table))
