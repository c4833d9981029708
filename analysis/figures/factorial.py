"""The size × thumb-opposition factorial's interaction plot (docs/analysis.md, "Size × opposition
factorial"): x = size, a line per opposition level, the cells' 95% intervals (analysis/factorial.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..factorial import POOLED, factor_levels, factors_of, level_label
from ..keys import cpg_sort_key
from .common import cpg_label, hand_label, plt

LINE_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange")


def plot_interaction(table: pd.DataFrame, hand=None, level: float = 0.95):
    """Interaction plot: a panel per object (columns) × CPG (rows), plus a 'pooled' panel at the
    top right (mean over objects × CPGs). x = the first factor (size: 'iCub size', 'DLR size'),
    a line per level of the second (opposition), error bars the 95% CI of the cell mean; each
    panel notes the interaction estimate and its CI."""
    fa, fb = factors_of(table)
    hands = list(dict.fromkeys(table["hand"]))
    hand = hands[0] if hand is None else hand
    t = table[(table["hand"] == hand) & (table["kind"] == "cell")]
    eff = table[(table["hand"] == hand) & (table["kind"] == "effect")]
    la, lb = factor_levels(t[fa], fa), factor_levels(t[fb], fb)
    objs = [o for o in dict.fromkeys(t["object"]) if o != POOLED]
    cpgs = sorted({c for c in t["cpg"] if c != POOLED}, key=cpg_sort_key)
    pooled = (t["object"] == POOLED).any()
    nr, nc = max(len(cpgs), 1), len(objs) + int(pooled)
    fig = plt.figure(figsize=(2.9 * nc + 0.8, 2.5 * nr + 1.0))
    gs = fig.add_gridspec(nr, nc)
    panels = [(r, c, obj, cpg) for r, cpg in enumerate(cpgs) for c, obj in enumerate(objs)]
    if pooled:
        panels.append((0, len(objs), POOLED, POOLED))
    first = None
    dodge = 0.06 * (np.arange(len(lb)) - (len(lb) - 1) / 2)
    for r, c, obj, cpg in panels:
        ax = fig.add_subplot(gs[r, c], sharey=first)
        first = first or ax
        d = t[(t["object"] == obj) & (t["cpg"] == cpg)]
        for j, b in enumerate(lb):
            e = d[d[fb] == b].set_index(fa).reindex(la)
            x = np.arange(len(la)) + dodge[j]
            m = e["mean"].to_numpy(float)
            lo = np.where(np.isfinite(e["ci_lo"]), m - e["ci_lo"], 0.0)
            hi = np.where(np.isfinite(e["ci_hi"]), e["ci_hi"] - m, 0.0)
            ax.errorbar(x, m, yerr=[lo, hi], marker="o", ms=4, capsize=3, lw=1.3,
                        color=LINE_COLOURS[j % len(LINE_COLOURS)], label=level_label(fb, b, hand))
        ax.set_xticks(range(len(la)), [level_label(fa, a, hand) for a in la])
        ax.set_xlim(-0.4, len(la) - 0.6)
        ax.margins(y=0.18)     # room for the interaction note
        ax.grid(alpha=0.3)
        if obj == POOLED:
            k = int(d["n_blocks"].max()) if len(d) else 0
            ax.set_title(f"pooled ({k} object × CPG blocks)", fontsize=9)
        else:
            ax.set_title(f"{obj} · {cpg_label(cpg)}", fontsize=9)
        if c == 0 or obj == POOLED:
            ax.set_ylabel("final reward (rad)")
        ie = eff[(eff["object"] == obj) & (eff["cpg"] == cpg) & (eff["effect"] == f"{fa}:{fb}")]
        if len(ie) and np.isfinite(ie["mean"].iloc[0]):
            e = ie.iloc[0]
            ci = (f" [{e['ci_lo']:.2f}, {e['ci_hi']:.2f}]" if np.isfinite(e["ci_lo"]) else "")
            ax.text(0.03, 0.97, f"interaction {e['mean']:.2f}{ci}", transform=ax.transAxes,
                    ha="left", va="top", fontsize=7)
        if d["mean"].isna().all():
            ax.text(0.5, 0.5, "no finished runs", transform=ax.transAxes, ha="center", va="center",
                    color="0.5")
    if first is not None:
        handles, labels = first.get_legend_handles_labels()
        fig.legend(handles, labels, loc="upper right", ncol=len(labels), frameon=False)
    fig.suptitle(f"Size × thumb opposition — {hand_label(hand)} (final reward: mean over seeds, "
                 f"{level:.0%} CI)", x=0.02, ha="left", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
