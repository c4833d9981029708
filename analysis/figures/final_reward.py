"""The final-reward heatmap of one hand: the table of analysis/tables.py drawn as objects × CPGs."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..keys import split_groups, split_label, varying_split_keys
from ..tables import mean_std_label
from .common import cpg_label, cpgs_of, hand_label, plt


def plot_final_reward_heatmap(table: pd.DataFrame, hand):
    """Heat map rows objects × columns CPGs, cell = mean ± std (paper value below); best boxed.
    Where learner / scale / opposition vary within the hand, a row per object × their levels
    (labelled e.g. 'small sphere · cma_es')."""
    from matplotlib.patches import Rectangle

    h = table[table["hand"] == hand]
    keys = varying_split_keys(h)
    levels = [split_label(lv, keys) for lv, _g in split_groups(h)] if keys else [""]
    h = h.assign(_lv=[split_label(e, keys) for e in h[keys].to_dict("records")] if keys else "")
    objs = [(o, lv) for o in dict.fromkeys(h["object"]) for lv in levels
            if ((h["object"] == o) & (h["_lv"] == lv)).any()]
    cpgs = cpgs_of(h)
    m = np.full((len(objs), len(cpgs)), np.nan)
    for _, e in h.iterrows():
        m[objs.index((e["object"], e["_lv"])), cpgs.index(e["cpg"])] = e["mean"]
    fig, ax = plt.subplots(figsize=(1.9 * len(cpgs) + 2.2 + 0.8 * bool(keys), 0.55 * len(objs) + 1.6))
    im = ax.imshow(np.ma.masked_invalid(m), cmap="viridis", aspect="auto")
    fig.colorbar(im, ax=ax, label="final reward (rad)")
    labels = {o: f"{s} {sh}" for o, s, sh in h[["object", "size", "shape"]].itertuples(index=False)}
    ax.set_yticks(range(len(objs)), [labels[o] + (f" · {lv}" if lv else "") for o, lv in objs])
    ax.set_xticks(range(len(cpgs)), [cpg_label(c) for c in cpgs])
    ax.set_xlabel("CPG")
    ax.set_ylabel("object")
    finite = m[np.isfinite(m)]
    mid = (finite.min() + finite.max()) / 2 if finite.size else 0
    for _, e in h.iterrows():
        i, j = objs.index((e["object"], e["_lv"])), cpgs.index(e["cpg"])
        txt = mean_std_label(e["mean"], e["std"])
        if e["n"] < h["n"].max() or e["n_unfinished"]:
            txt += f" (n={e['n']})"
        if np.isfinite(e["paper"]):
            txt += f"\n(paper {e['paper']:.2f}{'*' if e['paper_best'] else ''})"
        colour = "black" if np.isfinite(e["mean"]) and e["mean"] > mid else "white"
        ax.text(j, i, txt, ha="center", va="center", fontsize=7, color=colour,
                fontweight="bold" if e["best"] else "normal")
        if e["best"]:
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", lw=2.5,
                                   label="best"))
    ax.set_title(f"Final reward — {hand_label(hand)} (mean ± std over seeds; red box: best; "
                 f"*: paper's best)", fontsize=9)
    fig.tight_layout()
    return fig


