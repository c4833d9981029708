"""The paper's numbers, copied into the project (the paper folder outside it is never read).

paper_final_rewards.csv: Tables 3 (iCub) and 4 (DLR/HIT II): hand, size, shape, cpg, final_reward.
paper_table5_out_vector.csv: Table 5: out samples of the DLR index PIP for the three spheres.
PAPER_FIGURES: what each of the paper's result figures (5–18) shows — which of our figures redraws it.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import pandas as pd

HERE = Path(__file__).resolve().parent


class PaperFigure(NamedTuple):
    number: int
    kind: str          # our figure: reward_curves, contacts, fingertips, joints or gates
    hand: str          # the paper's hand: icub / dlr
    object: str | None  # None: all nine objects
    shows: str


# From the captions (the figures themselves are lost). Figs 16 and 18 are the bottom row of our gates
# figure (the same runs' reward), so they share its file with Figs 15 and 17.
PAPER_FIGURES = (
    PaperFigure(5, "reward_curves", "icub", None, "iCub reward over 5000 trials, nine objects, four CPGs"),
    PaperFigure(6, "contacts", "icub", "sphere_large", "iCub contacts, large sphere, four CPGs"),
    PaperFigure(7, "contacts", "icub", "sphere_small", "iCub contacts, small sphere, four CPGs"),
    PaperFigure(8, "fingertips", "icub", "sphere_small", "iCub fingertip paths, small sphere (CPG-C, CPG-H)"),
    PaperFigure(9, "joints", "icub", "sphere_small", "iCub joint trajectories, small sphere (H: desired and real)"),
    PaperFigure(10, "reward_curves", "dlr", None, "DLR/HIT II reward over 5000 trials, nine objects, four CPGs"),
    PaperFigure(11, "contacts", "dlr", "sphere_large", "DLR/HIT II contacts, large sphere, four CPGs"),
    PaperFigure(12, "fingertips", "dlr", "sphere_large", "DLR/HIT II fingertip paths, large sphere (CPG-S, CPG-C)"),
    PaperFigure(13, "joints", "dlr", "sphere_large", "DLR/HIT II joint trajectories, large sphere"),
    PaperFigure(14, "contacts", "dlr", "cube_small", "DLR/HIT II contacts, small cube, four CPGs"),
    PaperFigure(15, "gates", "icub", "sphere_small", "iCub CPG-H gates over learning, small sphere, two seeds"),
    PaperFigure(16, "gates", "icub", "sphere_small", "iCub CPG-H reward, small sphere, the same two seeds"),
    PaperFigure(17, "gates", "dlr", "sphere_small", "DLR/HIT II CPG-H gates over learning, small sphere, two seeds"),
    PaperFigure(18, "gates", "dlr", "sphere_small", "DLR/HIT II CPG-H reward, small sphere, the same two seeds"),
)


@lru_cache(maxsize=None)
def _final() -> pd.DataFrame:
    return pd.read_csv(HERE / "paper_final_rewards.csv")


@lru_cache(maxsize=None)
def _table5() -> pd.DataFrame:
    return pd.read_csv(HERE / "paper_table5_out_vector.csv")


def final_rewards() -> pd.DataFrame:
    """Tables 3 and 4 (a copy)."""
    return _final().copy()


def table5() -> pd.DataFrame:
    """Table 5 (a copy): sample, phase, sphere_small, sphere_medium, sphere_large."""
    return _table5().copy()


def paper_hand(name) -> str | None:
    """Map a config hand name onto the paper's ('icub' / 'dlr'), None if neither."""
    n = str(name).lower()
    if "icub" in n:
        return "icub"
    if "dlr" in n or "hit" in n:
        return "dlr"
    return None
