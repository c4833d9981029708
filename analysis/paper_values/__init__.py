"""The paper's numbers, copied into the project (the paper folder outside it is never read).

paper_final_rewards.csv: Tables 3 (iCub) and 4 (DLR/HIT II): hand, size, shape, cpg, final_reward.
paper_table5_out_vector.csv: Table 5: out samples of the DLR index PIP for the three spheres.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent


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
