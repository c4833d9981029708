"""The still part of an animation frame (cpg_lab/replay/animation.py), drawn once by matplotlib: the title,
the place of the picture, and under it the rollout's contact timeline and object angle, with where the
cursor of a moment goes on them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cpg_lab.names import FINGER_COLOURS
from cpg_lab.records import FINGERS

# Heights as shares of the frame, top to bottom (the rest are margins and the time axis's labels).
TITLE, PICTURE, CONTACTS, ANGLE = 0.085, 0.60, 0.075, 0.15
GAP, LEFT, RIGHT = 0.012, 0.10, 0.02
FINGER_ROWS = {finger: row for row, finger in enumerate(reversed(FINGERS))}  # index on top


@dataclass
class Layout:
    """The still frame and where things go on it, in pixels (x right, y down from the top left)."""
    background: np.ndarray  # (height, width, 3) uint8
    picture: tuple[int, int, int, int]  # left, top, right, bottom (exclusive) of the picture's place
    cursor_top: int
    cursor_bottom: int
    x_of_time: tuple[float, float]  # x = a + b·t
    y_of_angle: tuple[float, float]  # y = a + b·angle

    def cursor_x(self, t: float) -> int:
        a, b = self.x_of_time
        return int(round(a + b * t))

    def angle_y(self, angle: float) -> int:
        a, b = self.y_of_angle
        return int(round(a + b * angle))


def _pixel_map(ax, fig_height: int, horizontal: bool) -> tuple[float, float]:
    """(a, b) with pixel = a + b · data value along one axis of `ax` (y counted from the top)."""
    to_px = ax.transData.transform
    if horizontal:
        (x0, _), (x1, _) = to_px([(0.0, 0.0), (1.0, 0.0)])
        return float(x0), float(x1 - x0)
    (_, y0), (_, y1) = to_px([(0.0, 0.0), (0.0, 1.0)])
    return fig_height - float(y0), -float(y1 - y0)


def _runs(mask: np.ndarray, t: np.ndarray, dt: float) -> list[tuple[float, float]]:
    """(start, width) of each run of True in `mask`; step k covers (t_k − dt, t_k]."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(float(t[a] - dt), float(t[b - 1] - t[a] + dt)) for a, b in zip(edges[::2], edges[1::2])]


def draw_layout(t: np.ndarray, contact: np.ndarray, angle: np.ndarray, title: str, subtitle: str,
                width: int, height: int, dt: float) -> Layout:
    """The still frame for a rollout: time t (s) per step, its contact state (index + 2·thumb) and the
    object's angle (rad)."""
    t, contact, angle = (np.asarray(a) for a in (t, contact, angle))
    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)  # on its own canvas: no pyplot, no backend
    FigureCanvasAgg(fig)
    fig.patch.set_facecolor("white")
    fig.text(0.012, 1 - 0.012, title, ha="left", va="top", fontsize=11, weight="bold")
    fig.text(0.012, 1 - 0.012 - 0.045, subtitle, ha="left", va="top", fontsize=9)
    top = 1 - TITLE - PICTURE - GAP
    span = (LEFT, 1 - LEFT - RIGHT)
    ax_c = fig.add_axes((span[0], top - CONTACTS, span[1], CONTACTS))
    ax_a = fig.add_axes((span[0], top - CONTACTS - GAP - ANGLE, span[1], ANGLE), sharex=ax_c)
    t_lo, t_hi = float(t[0] - dt), float(t[-1])
    for finger, row in FINGER_ROWS.items():
        bit = 1 << FINGERS.index(finger)
        ax_c.broken_barh(_runs((contact & bit) > 0, t, dt), (row + 0.15, 0.7), color=FINGER_COLOURS[finger])
    ax_c.set_yticks([row + 0.5 for row in FINGER_ROWS.values()], list(FINGER_ROWS), fontsize=8)
    ax_c.set_ylim(0, len(FINGER_ROWS))
    ax_c.set_ylabel("touching", fontsize=8)
    ax_c.tick_params(labelbottom=False, length=0)
    ax_a.plot(t, angle, color="0.15", lw=1.2)
    lo, hi = float(np.min(angle)), float(np.max(angle))
    pad = max(0.08 * (hi - lo), 1e-3)
    ax_a.set_ylim(lo - pad, hi + pad)
    ax_a.set_ylabel("object\nangle (rad)", fontsize=8)
    ax_a.set_xlabel("time (s)", fontsize=8, labelpad=1)
    ax_a.tick_params(labelsize=7)
    ax_a.grid(alpha=0.3)
    ax_a.set_xlim(t_lo, t_hi)
    fig.canvas.draw()
    background = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    box_c, box_a = ax_c.get_window_extent(), ax_a.get_window_extent()
    layout = Layout(background=background,
                    picture=(0, int(round(TITLE * height)), width, int(round((TITLE + PICTURE) * height))),
                    cursor_top=int(round(height - box_c.y1)), cursor_bottom=int(round(height - box_a.y0)),
                    x_of_time=_pixel_map(ax_a, height, True), y_of_angle=_pixel_map(ax_a, height, False))
    return layout
