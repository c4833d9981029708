"""What every logger is given and how it is asked (docs/app.md, "Watching runs as they learn").

A logger sees the run's trials as the rows the run appends to trials.parquet, under the same column
names (cpg_lab/records.py), so nothing here lists what is logged: every numeric value of a row is.
"""
from __future__ import annotations

import importlib.util
import math
from numbers import Real
from typing import Protocol

import pandas as pd

from cpg_lab import records
from cpg_lab.config.errors import ConfigError

EXTRA = 'pip install -e ".[loggers]"'


class RunLogger(Protocol):
    """One destination of a run's curves; the composition (composite.py) calls it, guarded."""

    name: str
    every: int

    def log(self, step: int, values: dict[str, float]) -> None:
        """The values of trial `step` (every finite number of its row but the trial itself)."""

    def checkpointed(self) -> None:
        """A checkpoint was just written: what was logged before it must survive a kill."""

    def finish(self, result: dict) -> None:
        """The run finished: result.json's dict, as written."""

    def close(self, status: str) -> None:
        """The run ends otherwise: "stopped" (a signal, resumable) or "failed"."""


def metrics_of(row: dict) -> dict[str, float]:
    """A trials.parquet row as a logger's values: every finite number under its column name, but the
    trial (the step) and the words (the object's name)."""
    return {k: float(v) for k, v in row.items()
            if k != records.TRIAL and isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(v)}


def evaluated(row: dict) -> bool:
    return math.isfinite(row.get(records.REWARD_EVAL, math.nan))


def wanted(every: int, trials: int, step: int, row: dict) -> bool:
    """Every `every`-th trial (as the log lines count them), the last, and every noise-free evaluation."""
    return (step + 1) % every == 0 or step == trials - 1 or evaluated(row)


def rows_of(frame: pd.DataFrame | None) -> list[dict]:
    """A checkpoint's trials as rows (what a resumed run's loggers may lack)."""
    return [] if frame is None or frame.empty else frame.to_dict("records")


def require(module: str, logger: str) -> None:
    """One line naming the extra when a logger's library is not installed."""
    try:
        found = importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise ConfigError(f"logger={logger} needs the {module} package, which is not installed: {EXTRA}")
