"""What every figure shares: the backend, colours, saving, grid dressing; the labels and selections
of analysis/selection.py, re-exported for the figure modules."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

if "MPLBACKEND" not in os.environ and "ipykernel" not in sys.modules:
    matplotlib.use("Agg")   # headless by default; notebooks keep their inline backend

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cpg_lab.names import FINGER_COLOURS  # noqa: E402,F401 - the animation's too

from ..keys import cpg_key  # noqa: E402
from ..selection import (DETAIL_KINDS, DETAILS, HAND_LABELS, band_over_seeds, cpg_label, cpgs_of,  # noqa: E402,F401
                         detail_figures, details_level, hand_label, hand_order, moving_average,
                         object_grid, objects_of, ordered, pick_runs, slug)

CPG_COLOURS = {"S": "tab:green", "M": "tab:orange", "C": "tab:blue", "H": "tab:red"}
GATE_COLOURS = {"C": "tab:blue", "M": "tab:orange", "S": "tab:green"}
def cpg_colour(name) -> str:
    k = cpg_key(name)
    if k in CPG_COLOURS:
        return CPG_COLOURS[k]
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return palette[hash(str(name)) % len(palette)]


def save(fig, out_dir, name: str, formats=("png", "pdf"), dpi: int = 110) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for fmt in formats:
        f = out_dir / f"{name}.{fmt}"
        fig.savefig(f, dpi=dpi)
        files.append(f)
    plt.close(fig)
    return files


def grid_legend(fig, axes, max_columns: int = 6, **kwargs) -> int:
    """One figure legend for a grid of panels: every label once, in the order first drawn.
    Returns how many labels it holds."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if handles:
        fig.legend(handles, labels, loc="upper right", frameon=False, ncol=min(len(labels), max_columns), **kwargs)
    return len(labels)


def finish_grid_panel(ax, empty: bool, bottom: bool, left: bool, ylabel: str = "reward (rad)") -> None:
    """The common dressing of a panel in an object grid: 'no runs' when empty, axis labels on the
    outer panels, a light grid."""
    if empty:
        ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center", va="center", color="0.5")
    if bottom:
        ax.set_xlabel("trial")
    if left:
        ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)

