"""CPG-H's selector gates over learning (paper Figs 15, 17) with the same runs' rewards (16, 18)."""

from __future__ import annotations

import pandas as pd

from cpg_lab.records import REWARD, TRIAL, gate_column

from ..loading import Runs, rows_for_window
from .common import GATE_COLOURS, hand_label, moving_average, plt

GATES = ("C", "M", "S")


def gate_data(runs: Runs, hand, obj, window: int = 50) -> pd.DataFrame:
    """Per H run (seed) × trial × gate: smoothed gate activation; plus the smoothed reward
    (gate '' and column ``reward_smooth``) — long format, one row per seed × trial × gate."""
    t = runs.trials
    t = t[(t["hand"] == hand) & (t["object"] == obj)]
    gcols = [gate_column(g) for g in GATES]
    parts = []
    for run, g in t.groupby("run", observed=True, sort=False):
        if not any(c in g.columns and g[c].notna().any() for c in gcols):
            continue
        info = runs.run_info(run)
        rows = rows_for_window(g, window)
        rs = moving_average(g[REWARD].to_numpy(), rows)
        for gate, c in zip(GATES, gcols):
            if c not in g.columns or g[c].isna().all():
                continue
            parts.append(pd.DataFrame({
                "run": run, "seed": info["seed"], "cpg": info["cpg"], "finished": info["finished"],
                TRIAL: g[TRIAL].to_numpy(), "gate": gate,
                "value": moving_average(g[c].to_numpy(), rows), "reward_smooth": rs,
                "size": info["size"], "shape": info["shape"]}))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        columns=["run", "seed", "cpg", "finished", TRIAL, "gate", "value", "reward_smooth",
                 "size", "shape"])


def plot_gates(data: pd.DataFrame, hand, window: int = 50):
    """Top row: a panel per seed, a line per gate; bottom row: that seed's reward."""
    seeds = sorted(data["seed"].unique(), key=lambda s: (s is None, s))
    n = max(len(seeds), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 5.2), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [2, 1]})
    for j, seed in enumerate(seeds):
        d = data[data["seed"] == seed]
        ax = axes[0][j]
        for gate in GATES:
            e = d[d["gate"] == gate]
            if len(e):
                ax.plot(e[TRIAL], e["value"], color=GATE_COLOURS[gate], lw=1.2, label=f"gate {gate}")
        ax.set_title(f"seed {seed}" + ("" if d["finished"].iloc[0] else " (unfinished)"), fontsize=9)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("gate activation")
            ax.legend(fontsize=7)
        e = d[d["gate"] == d["gate"].iloc[0]]
        axes[1][j].plot(e[TRIAL], e["reward_smooth"], color="k", lw=1)
        axes[1][j].set_xlabel("trial")
        axes[1][j].grid(alpha=0.3)
        if j == 0:
            axes[1][j].set_ylabel("reward (rad)")
    if len(data):
        r0 = data.iloc[0]
        fig.suptitle(f"CPG-H selector gates — {hand_label(hand)}, {r0['size']} {r0['shape']} "
                     f"(moving average {window} trials)")
    fig.tight_layout()
    return fig
