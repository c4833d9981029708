"""One owner per run folder: an fcntl lock on `run.lock`, which names its holder (docs/app.md, "One owner").

The kernel's lock (flock) decides who owns the folder: it is released when its process ends, however
it ends, so a lock file whose lock is free is stale and is taken over. The file's text only says who
holds it: one line of JSON with `host`, `pid` and `started_at` (UTC, ISO 8601).
"""
from __future__ import annotations

import errno
import fcntl
import json
import os
import socket
import time
from pathlib import Path

from cpg_lab.config.errors import ConfigError

LOCK = "run.lock"
HOLDER_KEYS = ("host", "pid", "started_at")


class RunLocked(ConfigError):
    """Another live process owns the run folder."""


def holder_text() -> str:
    """This process as a lock's holder: one line of JSON."""
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    return json.dumps({"host": socket.gethostname(), "pid": os.getpid(), "started_at": started}) + "\n"


def parse_holder(text: str) -> dict | None:
    """The holder a lock file names; None if the text is not a cpg_lab lock's."""
    try:
        holder = json.loads(text)
    except ValueError:
        return None
    if not isinstance(holder, dict) or not all(k in holder for k in HOLDER_KEYS):
        return None
    return holder


def describe(holder: dict) -> str:
    return f"pid {holder['pid']} on {holder['host']} (started {holder['started_at']})"


def _read(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while chunk := os.read(fd, 65536):
        chunks.append(chunk)
    return b"".join(chunks).decode(errors="replace")


class RunLock:
    """acquire() before the first trial, release() at every exit (the kernel releases it on a kill)."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / LOCK
        self._fd: int | None = None

    def _not_ours(self, what: str) -> ConfigError:
        return ConfigError(f"{self.path} is {what}, not a cpg_lab run lock: remove it if no program is using "
                           f"{self.path.parent}, then run the same command again")

    def acquire(self) -> str | None:
        """Own the folder, or raise RunLocked naming the holder. Returns a line to log when a stale lock
        (its process gone) was taken over, else None."""
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
            except OSError as err:
                if err.errno in (errno.ELOOP, errno.EISDIR):
                    raise self._not_ours("a link or a folder") from None
                raise ConfigError(f"{self.path} cannot be opened ({err.strerror}): the run folder must be "
                                  "writable; copy it to a disk you can write and run there") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as err:
                text = _read(fd)
                os.close(fd)
                if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise ConfigError(f"{self.path} cannot be locked ({err.strerror}): put the run folder on a "
                                      "disk that supports file locks (paths.output_dir=...)") from None
                holder = parse_holder(text)
                if holder is None:
                    raise self._not_ours("locked by another program") from None
                raise RunLocked(f"run folder {self.path.parent} is in use by {describe(holder)} ({self.path}): "
                                "wait for it to finish, or stop it; two processes would repeat the same "
                                "trials") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path, follow_symlinks=False).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # its holder removed it between our open and our lock: lock the new one
                os.close(fd)
                continue
            text = _read(fd)
            previous = parse_holder(text)
            if text.strip() and previous is None:
                os.close(fd)
                raise self._not_ours("a file of another program")
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, holder_text().encode())
            os.fsync(fd)
            self._fd = fd
            if previous is None:
                return None
            return (f"took over the stale lock {self.path} of {describe(previous)}: that process is gone "
                    "(the run resumes from its checkpoint)")

    def release(self) -> None:
        """Remove the lock file while still holding it, then unlock."""
        if self._fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass  # the lock is freed by close() all the same; the file left behind reads as stale
        os.close(self._fd)
        self._fd = None
