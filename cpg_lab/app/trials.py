"""A run's trials so far, as trials.parquet holds them (its columns: cpg_lab/records.py).

The run loop appends a row (a dict) per trial; every checkpoint folds the rows since the last one
into a single frame, which trials.parquet and the checkpoint are written from, and which a resumed
run starts from as it was read (never turned back into dicts, which would cost more than reading
it). A run that never stops and one resumed from any checkpoint therefore build their frames the
same way, and write the same bytes.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from cpg_lab.records import REWARD


class Trials:
    def __init__(self, folded: pd.DataFrame | None = None) -> None:
        self._folded = folded if folded is not None else pd.DataFrame()
        self._rows: list[dict] = []  # the trials since the last fold

    def __len__(self) -> int:
        return len(self._folded) + len(self._rows)

    def append(self, row: dict) -> None:
        self._rows.append(row)

    def frame(self) -> pd.DataFrame:
        """Every trial so far, one row each (columns in order of first appearance); folds the rows."""
        if self._rows:
            new = pd.DataFrame(self._rows)
            self._folded = new if self._folded.empty else pd.concat([self._folded, new], ignore_index=True)
            self._rows = []
        return self._folded

    def recent_rewards(self, n: int) -> np.ndarray:
        """The rewards of the last n trials (fewer, if there are not n)."""
        newest = [r[REWARD] for r in self._rows[-n:]]
        older = self._folded[REWARD].to_numpy()[max(0, len(self._folded) - (n - len(newest))):] \
            if len(newest) < n and not self._folded.empty else np.empty(0)
        return np.concatenate([older, np.asarray(newest, dtype=float)])

    def last(self, column: str) -> float:
        """The latest trial's value in `column`."""
        return float(self._rows[-1][column] if self._rows else self._folded[column].iloc[-1])
