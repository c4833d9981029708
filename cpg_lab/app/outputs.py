"""A run folder's files: atomic writes, the checkpoint, the finished mark (docs/architecture.md).

The checkpoint is data, never code (docs/app.md, "Checkpoints"): one `.npz` archive, read with
numpy's `allow_pickle=False`, holding
- `meta`: UTF-8 JSON `{"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "state": ...}`,
  where the state tree's arrays stand as `{"__ndarray__": [member, offset, shape, order]}` and its
  numpy scalars as `{"__scalar__": [member, offset]}`;
- `packed.N`: the state tree's arrays and scalars, end to end, one flat array per dtype (an archive
  member costs more to read than its bytes: a learner's state has dozens of small arrays); an array
  is `member[offset : offset + size]` in its shape, in C or Fortran order as it was laid out;
- `rows`: the trials so far, the very bytes of `trials.parquet` at that trial (read back as one frame).
Version 1 kept each array in a member of its own (`array.N`, referenced by name); it is read as well.
"""
from __future__ import annotations

import io
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cpg_lab.config.errors import ConfigError
from cpg_lab.records import FIRST_HYDRA, HYDRA, IDENTITY, RESULT, ROLLOUTS, TRIALS  # noqa: F401 - the folder's files, named in the contract
from cpg_lab.records import atomic_write_bytes  # noqa: F401 - the run writes as its copies are written
from cpg_lab.records import read_result

CHECKPOINT = "checkpoint.npz"
LEGACY_CHECKPOINT = "checkpoint.pkl"  # the pickle of older versions: never opened (it could run code)
CHECKPOINT_FORMAT = "cpg_lab checkpoint"
CHECKPOINT_VERSION = 2
FAILED = "failed.txt"  # the one-line error of a run that stopped (physics diverged); gone once it finishes


def parquet_bytes(frame: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    frame.to_parquet(buf, index=False)
    return buf.getvalue()


def write_parquet(path: Path, frame: pd.DataFrame) -> None:
    atomic_write_bytes(path, parquet_bytes(frame))


class WriteFailed(ConfigError):
    """A run-folder file could not be written (disk full, quota, read-only): the previous file is whole."""


def write_run_file(path: Path, data: bytes) -> None:
    """atomic_write_bytes, with an OSError turned into one line naming the path (the old file stays whole)."""
    try:
        atomic_write_bytes(path, data)
    except OSError as err:
        raise WriteFailed(f"could not write {path} ({err.strerror or err}): the previous {path.name}, if any, "
                          "is whole; free space (or fix the disk) and run the same command again to resume "
                          "from the last checkpoint") from None


# ---------------------------------------------------------------- the checkpoint as data
class PackedArrays:
    """The arrays of a state tree, packed one flat array per dtype (the module doc's `packed.N`)."""

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {}   # member → its arrays, flattened, in order
        self.sizes: dict[str, int] = {}
        self.members: dict[str, str] = {}              # dtype.str → member

    def add(self, value: np.ndarray | np.generic) -> dict:
        """The reference that stands for `value` in the JSON."""
        a = np.asarray(value)
        member = self.members.setdefault(a.dtype.str, f"packed.{len(self.members)}")
        offset = self.sizes.get(member, 0)
        order = "F" if a.flags.f_contiguous and not a.flags.c_contiguous else "C"
        self.parts.setdefault(member, []).append(a.ravel(order=order))
        self.sizes[member] = offset + a.size
        if isinstance(value, np.generic):
            return {"__scalar__": [member, offset]}
        return {"__ndarray__": [member, offset, list(a.shape), order]}

    def arrays(self) -> dict[str, np.ndarray]:
        return {member: np.concatenate(parts) for member, parts in self.parts.items()}


def to_plain(value: Any, arrays: PackedArrays | None = None) -> Any:
    """A state tree as JSON-able data; its arrays (and numpy scalars, kept exact) go into `arrays`.

    Accepts dicts with string keys, lists, tuples (read back as lists), str, int, float, bool, None,
    numpy arrays of a non-object dtype and numpy scalars; anything else (an object, bytes, a function)
    raises TypeError: a learner's state_dict() must be plain data (docs/architecture.md)."""
    arrays = PackedArrays() if arrays is None else arrays
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str) or k in ("__ndarray__", "__scalar__"):
                raise TypeError(f"checkpoint state: dict key {k!r} is not a plain string key")
            out[k] = to_plain(v, arrays)
        return out
    if isinstance(value, (list, tuple)):
        return [to_plain(v, arrays) for v in value]
    if isinstance(value, (np.ndarray, np.generic)):  # before float: np.float64 is one, and stays np.float64
        if value.dtype.hasobject or value.dtype.kind == "V":
            raise TypeError(f"checkpoint state: an array of dtype {value.dtype} is not plain data")
        return arrays.add(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"checkpoint state: a {type(value).__name__} is not plain data "
                    "(numpy arrays, numbers, strings, lists, dicts)")


def _unpacked(ref: Any, arrays: dict[str, np.ndarray], scalar: bool) -> Any:
    """The array (or scalar) a reference stands for; version 1's references name a member of its own."""
    if isinstance(ref, str):
        return np.array(arrays[ref])[()] if scalar else np.array(arrays[ref])
    if scalar:
        member, offset = ref
        return arrays[member][int(offset)]
    member, offset, shape, order = ref
    if int(offset) < 0 or order not in ("C", "F"):
        raise ValueError("a damaged array reference")
    flat = arrays[member]
    size = int(np.prod(shape, dtype=np.int64))
    return np.array(flat[int(offset):int(offset) + size].reshape(shape, order=order))


def from_plain(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    """The inverse of to_plain: `arrays` maps member names to arrays (an archive's, read once)."""
    if isinstance(value, dict):
        if set(value) == {"__ndarray__"}:
            return _unpacked(value["__ndarray__"], arrays, scalar=False)
        if set(value) == {"__scalar__"}:
            return _unpacked(value["__scalar__"], arrays, scalar=True)
        return {k: from_plain(v, arrays) for k, v in value.items()}
    if isinstance(value, list):
        return [from_plain(v, arrays) for v in value]
    return value


def checkpoint_bytes(state: dict, rows_parquet: bytes) -> bytes:
    """A checkpoint file's bytes: the state tree as JSON + packed arrays, the rows as parquet (module doc)."""
    arrays = PackedArrays()
    meta = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "state": to_plain(state, arrays)}
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
             rows=np.frombuffer(rows_parquet, dtype=np.uint8), **arrays.arrays())
    return buf.getvalue()


def read_checkpoint_bytes(data: bytes) -> tuple[dict, pd.DataFrame]:
    """(state, trials so far) of a checkpoint file; ValueError (or another error of the readers) if it
    is damaged, CheckpointTooNew if a later version of cpg_lab wrote it. Nothing in it can run as code."""
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        meta = json.loads(archive["meta"].tobytes().decode())
        if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
            raise ValueError("not a cpg_lab checkpoint")
        if not isinstance(meta.get("version"), int):
            raise ValueError("no format version")
        if meta["version"] > CHECKPOINT_VERSION:
            raise CheckpointTooNew(meta["version"])
        arrays = {name: archive[name] for name in archive.files if name not in ("meta", "rows")}
        state = from_plain(meta["state"], arrays)
        rows = pd.read_parquet(io.BytesIO(archive["rows"].tobytes()))
    return state, rows


class CheckpointTooNew(Exception):
    """A checkpoint of a later format version than this code reads."""


def ensure_writable(folder: Path, key: str = "paths.output_dir") -> None:
    """Create `folder` and write a file in it, or stop with one line naming the config key."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as err:
        raise ConfigError(f"{key}={folder} cannot be written ({err.strerror}): "
                          f"set {key} to a folder you can write") from None


def unwritable_run_folder(folder: Path, reason: str) -> ConfigError:
    return ConfigError(f"run folder {folder} cannot be written ({reason}): copy it to a disk you can write "
                       "and run there (paths.output_dir=...)")


class RunFolder:
    def __init__(self, path: Path):
        self.path = Path(path)

    def check_writable(self) -> None:
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            tempfile.TemporaryFile(dir=self.path).close()
        except OSError as err:
            raise unwritable_run_folder(self.path, err.strerror) from None

    @property
    def finished(self) -> bool:
        return (self.path / RESULT).is_file()

    def read_result(self) -> dict:
        """The finished run's result.json; a corrupt one is one line that says how to finish it again."""
        try:
            return read_result(self.path)
        except ValueError as err:
            raise ConfigError(f"{self.path}: {err}: delete it, and the same command finishes the run again "
                              "from its last checkpoint") from None

    def write_result(self, result: dict) -> None:
        write_run_file(self.path / RESULT, (json.dumps(result, indent=2) + "\n").encode())
        (self.path / FAILED).unlink(missing_ok=True)

    def write_failure(self, message: str) -> None:
        """Mark a run that stopped with an error (its checkpoint, if any, stays: it resumes from there)."""
        write_run_file(self.path / FAILED, (message + "\n").encode())

    def write_trials(self, trials: pd.DataFrame) -> bytes:
        """trials.parquet from the trials so far; returns its bytes (the checkpoint holds the same)."""
        data = parquet_bytes(trials)
        write_run_file(self.path / TRIALS, data)
        return data

    def write_rollout(self, trial: int, columns: dict, object_name: str | None = None) -> Path:
        """rollouts/trial_N.parquet; with several objects, rollouts/<object>/trial_N.parquet."""
        folder = self.path / ROLLOUTS if object_name is None else self.path / ROLLOUTS / object_name
        path = folder / f"trial_{trial:06d}.parquet"
        write_run_file(path, parquet_bytes(pd.DataFrame(columns)))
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
        write_run_file(first / IDENTITY, identity.encode())

    def restore_first_config(self) -> str | None:
        """For a finished run: put .hydra/ back as the run was made; returns the config that decided
        its numbers, as kept (None where none was)."""
        first = self.path / FIRST_HYDRA
        if not first.is_dir():
            return None
        hydra_dir = self.path / HYDRA
        for f in first.iterdir():
            if f.name != IDENTITY and hydra_dir.is_dir():
                shutil.copy2(f, hydra_dir / f.name)
        saved = first / IDENTITY
        return saved.read_text() if saved.is_file() else None

    @property
    def checkpoint_path(self) -> Path:
        return self.path / CHECKPOINT

    def save_checkpoint(self, state: dict, rows_parquet: bytes) -> None:
        """checkpoint.npz, atomically: `state` (plain data, see to_plain) and the rows' parquet bytes."""
        write_run_file(self.checkpoint_path, checkpoint_bytes(state, rows_parquet))

    def load_checkpoint(self) -> tuple[dict, pd.DataFrame] | None:
        """(state, trials so far) of the checkpoint, None if there is none. An old pickle is never opened."""
        path = self.checkpoint_path
        if not path.exists():
            legacy = self.path / LEGACY_CHECKPOINT
            if legacy.exists():
                raise ConfigError(f"{legacy} is a checkpoint of an old cpg_lab, a pickle, which can run code when "
                                  f"read, so it is not read: resume it with the cpg_lab that made it, or delete "
                                  f"it to restart this run from trial 0")
            return None
        try:
            state, rows = read_checkpoint_bytes(path.read_bytes())
            if not isinstance(state, dict) or not {"next_trial", "experiment", "evals", "config"} <= set(state) \
                    or len(rows) != state["next_trial"]:
                raise ValueError("missing keys")
        except CheckpointTooNew as err:
            raise ConfigError(f"checkpoint {path} has format version {err.args[0]}, newer than this cpg_lab reads "
                              f"({CHECKPOINT_VERSION}): resume it with the cpg_lab that made it, or delete it to "
                              "restart this run from trial 0") from None
        except Exception as err:  # any damage means the same thing to the user
            raise ConfigError(f"checkpoint {path} is corrupt ({type(err).__name__}): delete it to restart "
                              "this run from trial 0") from None
        return state, rows

    def clear(self) -> None:
        """Remove a previous run's results (overwrite=true), keeping Hydra's files."""
        for name in (RESULT, CHECKPOINT, LEGACY_CHECKPOINT, TRIALS, FAILED):
            (self.path / name).unlink(missing_ok=True)
        shutil.rmtree(self.path / ROLLOUTS, ignore_errors=True)
        shutil.rmtree(self.path / FIRST_HYDRA, ignore_errors=True)
