"""Clean stops: SIGTERM and SIGINT end a run after its current trial, with a checkpoint (docs/app.md).

While a run's trials go on, `StopSignals` turns SIGTERM, SIGINT and, where a job scheduler's code
has a handler on it, SIGUSR2 (submitit's signal for a time limit or a preemption) into a request the
run loop reads after each trial. A second signal stops at once (KeyboardInterrupt): the last
checkpoint is kept. After the stop's checkpoint, `hand_over()` gives the signal to the handler that
was there before (submitit's: it checkpoints the job and requeues it, and the requeued job resumes).
"""
from __future__ import annotations

import signal
import threading

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
SCHEDULER_SIGNALS = (signal.SIGUSR2,)  # caught only where something already handles it


class RunStopped(Exception):
    """A run stopped cleanly on a signal; the message says where it resumes."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.exit_code = 128 + signum  # the shell's convention for "ended by this signal"


def signal_name(signum: int) -> str:
    return signal.Signals(signum).name


def _handled_elsewhere(handler) -> bool:
    return callable(handler) and handler is not signal.default_int_handler


class StopSignals:
    """`with StopSignals() as stop:` … `if stop.requested:` (the signal number, or None)."""

    def __init__(self) -> None:
        self.requested: int | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> "StopSignals":
        if threading.current_thread() is not threading.main_thread():
            return self  # signals reach the main thread only; a launcher's worker thread stops as before
        for sig in STOP_SIGNALS + SCHEDULER_SIGNALS:
            previous = signal.getsignal(sig)
            if sig in SCHEDULER_SIGNALS and not _handled_elsewhere(previous):
                continue
            self._previous[sig] = previous
            signal.signal(sig, self._on_signal)
        return self

    def _on_signal(self, signum, frame) -> None:
        if self.requested is not None:  # the second one: stop now, keep the last checkpoint
            self.restore()
            raise KeyboardInterrupt
        self.requested = signum

    def restore(self) -> None:
        for sig, previous in self._previous.items():
            signal.signal(sig, signal.SIG_DFL if previous is None else previous)  # None: set outside Python
        self._previous = {}

    def __exit__(self, *exc) -> None:
        self.restore()

    def hand_over(self) -> None:
        """Give the requested signal to the handler that was there before, if it is a program's own
        (e.g. submitit's requeue); Python's and the system's defaults are not called."""
        previous = self._previous.get(self.requested)
        self.restore()
        if self.requested is not None and _handled_elsewhere(previous):
            previous(self.requested, None)
