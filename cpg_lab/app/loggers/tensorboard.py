"""logger=tensorboard: event files in the run folder, written with tensorboard's own writer (no
TensorFlow, no torch), so that `tensorboard --logdir` on a sweep's folder overlays its runs by name.

A resumed run opens a new event file that starts with a restart mark at the trial it resumes from:
TensorBoard's readers drop what an earlier file holds from that step on (the trials after the last
checkpoint, which the resumed run computes again), so each curve has every step once.
"""
from __future__ import annotations

import logging
import time
from pathlib import Path

from cpg_lab import records
from cpg_lab.app.loggers.base import metrics_of, require, wanted

log = logging.getLogger("cpg_lab")

EVENTS = "events.out.tfevents."  # how tensorboard's writer names its files, and how its readers find them


def event_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob(EVENTS + "*") if p.is_file())


def _stamp(path: Path) -> int:
    try:
        return int(path.name[len(EVENTS):].split(".")[0])
    except ValueError:
        return 0


def _after(existing: list[Path]) -> None:
    """Wait until the new file's name (its first field is the second it was made) sorts after every
    existing one: the readers take a folder's files in name order, and the restart mark must come last."""
    latest = max((_stamp(p) for p in existing), default=0)
    while int(time.time()) <= latest:
        time.sleep(latest + 1 - time.time() + 0.01)


class TensorBoardLogger:
    name = "tensorboard"

    def __init__(self, node, run_dir: Path, trials: int, start: int, done: list[dict]):
        require("tensorboard", self.name)
        from tensorboard.compat.proto.event_pb2 import Event, SessionLog
        from tensorboard.compat.proto.summary_pb2 import Summary
        from tensorboard.summary.writer.event_file_writer import EventFileWriter

        self._event, self._summary = Event, Summary
        self.every, self.trials = int(node.every), trials
        existing = event_files(run_dir)
        if start == 0:  # the run starts from its first trial again: its old curves go with its old trials
            for p in existing:
                p.unlink(missing_ok=True)
            existing = []
        _after(existing)
        self.writer = EventFileWriter(str(run_dir), flush_secs=float(node.flush_secs))
        self.writer.add_event(Event(wall_time=time.time(), step=start,
                                    session_log=SessionLog(status=SessionLog.START)))
        if not existing:  # a logger turned on for a run that had none: its curves from trial 0
            for row in done[:start]:
                step = int(row[records.TRIAL])
                if wanted(self.every, trials, step, row):
                    self.log(step, metrics_of(row))
        self.writer.flush()
        log.info("logging to TensorBoard: event files in %s", run_dir)

    def log(self, step: int, values: dict[str, float]) -> None:
        summary = self._summary(value=[self._summary.Value(tag=k, simple_value=v) for k, v in values.items()])
        self.writer.add_event(self._event(wall_time=time.time(), step=step, summary=summary))

    def checkpointed(self) -> None:
        self.writer.flush()

    def finish(self, result: dict) -> None:
        self.writer.close()

    def close(self, status: str) -> None:
        self.writer.close()
