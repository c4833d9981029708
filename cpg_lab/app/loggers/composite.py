"""Several loggers as one (logger=[tensorboard,mlflow]): each is given the trials it wants, and one
that fails mid-run is dropped with a warning: a dashboard that goes away never stops the science."""
from __future__ import annotations

import logging

from cpg_lab.app.loggers.base import RunLogger, metrics_of, wanted

log = logging.getLogger("cpg_lab")


class Loggers:
    def __init__(self, loggers: list[RunLogger], trials: int):
        self.loggers, self.trials = list(loggers), trials

    def __bool__(self) -> bool:
        return bool(self.loggers)

    def _call(self, logger: RunLogger, call: str, *args) -> None:
        try:
            getattr(logger, call)(*args)
        except Exception as err:  # noqa: BLE001 - a logger's failure is its own, not the run's
            self.loggers.remove(logger)
            first = str(err).strip().splitlines()[0] if str(err).strip() else ""
            log.warning("logger=%s failed (%s: %s): the run goes on without it", logger.name,
                        type(err).__name__, first)
            if call not in ("finish", "close"):
                try:
                    logger.close("failed")
                except Exception:  # noqa: BLE001 - already reported
                    pass

    def log(self, step: int, row: dict) -> None:
        """Trial `step`'s row (as trials.parquet gets it) to each logger that wants this trial."""
        values = None
        for logger in list(self.loggers):
            if wanted(logger.every, self.trials, step, row):
                values = metrics_of(row) if values is None else values
                self._call(logger, "log", step, values)

    def checkpointed(self) -> None:
        for logger in list(self.loggers):
            self._call(logger, "checkpointed")

    def finish(self, result: dict) -> None:
        for logger in list(self.loggers):
            self._call(logger, "finish", result)
        self.loggers = []

    def close(self, status: str) -> None:
        for logger in list(self.loggers):
            self._call(logger, "close", status)
        self.loggers = []
