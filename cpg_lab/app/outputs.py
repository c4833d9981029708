"""A run folder's files: atomic writes, the checkpoint, the finished mark (docs/architecture.md)."""
from __future__ import annotations

import json
import os
import pickle
import shutil
import tempfile
from pathlib import Path

import pandas as pd

from cpg_lab.config.errors import ConfigError

RESULT = "result.json"
FIRST_HYDRA = "run_config"  # the .hydra/ files of a run's first start: Hydra rewrites .hydra/ at every launch
IDENTITY = "identity.yaml"  # in run_config/: the resolved config that decides the run's numbers
CHECKPOINT = "checkpoint.pkl"
TRIALS = "trials.parquet"
ROLLOUTS = "rollouts"
FAILED = "failed.txt"  # the one-line error of a run that stopped (physics diverged); gone once it finishes
HYDRA = ".hydra"  # Hydra's hydra.output_subdir: config.yaml, overrides.yaml of the last launch


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename: readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_parquet(path: Path, frame: pd.DataFrame) -> None:
    import io
    buf = io.BytesIO()
    frame.to_parquet(buf, index=False)
    atomic_write_bytes(path, buf.getvalue())


def ensure_writable(folder: Path, key: str = "paths.output_dir") -> None:
    """Create `folder` and write a file in it, or stop with one line naming the config key."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as err:
        raise ConfigError(f"{key}={folder} cannot be written ({err.strerror}): "
                          f"set {key} to a folder you can write") from None


class RunFolder:
    def __init__(self, path: Path):
        self.path = Path(path)

    def check_writable(self) -> None:
        ensure_writable(self.path, key="the run folder")

    @property
    def finished(self) -> bool:
        return (self.path / RESULT).is_file()

    def read_result(self) -> dict:
        return json.loads((self.path / RESULT).read_text())

    def write_result(self, result: dict) -> None:
        atomic_write_bytes(self.path / RESULT, (json.dumps(result, indent=2) + "\n").encode())
        (self.path / FAILED).unlink(missing_ok=True)

    def write_failure(self, message: str) -> None:
        """Mark a run that stopped with an error (its checkpoint, if any, stays: it resumes from there)."""
        atomic_write_bytes(self.path / FAILED, (message + "\n").encode())

    def write_trials(self, rows: list[dict]) -> None:
        write_parquet(self.path / TRIALS, pd.DataFrame(rows))

    def write_rollout(self, trial: int, columns: dict, object_name: str | None = None) -> Path:
        """rollouts/trial_N.parquet; with several objects, rollouts/<object>/trial_N.parquet."""
        folder = self.path / ROLLOUTS if object_name is None else self.path / ROLLOUTS / object_name
        path = folder / f"trial_{trial:06d}.parquet"
        write_parquet(path, pd.DataFrame(columns))
        return path

    def keep_first_config(self, identity: str) -> None:
        """When the run starts for the first time (or afresh): copy .hydra/ and the config that decides
        its numbers into run_config/ (Hydra rewrites .hydra/ at every launch, finished or not)."""
        first = self.path / FIRST_HYDRA
        if first.is_dir():
            return
        first.mkdir()
        hydra_dir = self.path / HYDRA
        if hydra_dir.is_dir():
            for f in hydra_dir.iterdir():
                shutil.copy2(f, first / f.name)
        atomic_write_bytes(first / IDENTITY, identity.encode())

    def restore_first_config(self, identity: str) -> bool:
        """For a finished run: put .hydra/ back as the run was made; returns whether the config that
        decides its numbers differs from `identity` (today's)."""
        first = self.path / FIRST_HYDRA
        if not first.is_dir():
            return False
        hydra_dir = self.path / HYDRA
        for f in first.iterdir():
            if f.name != IDENTITY and hydra_dir.is_dir():
                shutil.copy2(f, hydra_dir / f.name)
        saved = first / IDENTITY
        return saved.is_file() and saved.read_text() != identity

    def save_checkpoint(self, state: dict) -> None:
        atomic_write_bytes(self.path / CHECKPOINT, pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL))

    def load_checkpoint(self) -> dict | None:
        path = self.path / CHECKPOINT
        if not path.exists():
            return None
        try:
            state = pickle.loads(path.read_bytes())
            if not isinstance(state, dict) or not {"next_trial", "rows", "config"} <= set(state) \
                    or not {"experiment", "learner"} & set(state):
                raise ValueError("missing keys")
        except Exception as err:  # any unpickling failure means the same thing to the user
            raise ConfigError(f"checkpoint {path} is corrupt ({type(err).__name__}): delete it to restart "
                              "this run from trial 0") from None
        return state

    def clear(self) -> None:
        """Remove a previous run's results (overwrite=true), keeping Hydra's files."""
        for name in (RESULT, CHECKPOINT, TRIALS, FAILED):
            (self.path / name).unlink(missing_ok=True)
        shutil.rmtree(self.path / ROLLOUTS, ignore_errors=True)
        shutil.rmtree(self.path / FIRST_HYDRA, ignore_errors=True)
