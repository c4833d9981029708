"""Small copies of finished runs, for committing under results/ (docs/analysis.md).

A 5000-trial run folder holds ~1.2 MB of trials plus its checkpoint and rollouts; the paper grid is
216 of them. The reference copy of a run keeps what the figures and tables need and is read by
``load_runs`` like any run folder:

- ``trials.parquet`` in bins of ``every`` consecutive trials: the mean of every numeric column
  (NaN-aware: ``reward_eval`` exists only on evaluation trials), ``trial`` = the bin's first trial and
  ``trials_in_row`` = how many trials the row stands for. The final reward (mean of the last 5% of
  trials) is kept exactly when ``every`` divides the last 5% (25 does for 5000 trials), and
  ``load_runs`` weights rows by ``trials_in_row`` in any case;
- the last rollout (or the ones asked for); floats, here and in the trials, stored as float32
  (7 significant digits: the exact final reward stays in result.json); beside it, as it is, the
  JSON of the parameters that made it (cpg_lab/records.py), from which the rollout replays;
- ``result.json`` with ``downsampled_every`` added, ``.hydra/config.yaml`` and ``overrides.yaml``,
  and ``run_config/`` without hydra.yaml (so that run.py, skipping a restored copy, still checks it
  against today's config): its identity, and its config and overrides only where they differ from
  .hydra/'s (a run never relaunched has the same bytes in both); restoring puts them back.

Unfinished runs are not copied (a reference result is a finished one).

    python -m analysis.downsample outputs/multirun/paper_icub --to results/paper_grid_rad
    python -m analysis.downsample --restore results/paper_grid_rad --to outputs/multirun
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from cpg_lab.records import atomic_write_bytes
from cpg_lab.records import FIRST_HYDRA, HYDRA, IDENTITY, LAUNCH_FILES, RESULT, ROLLOUTS, TRIAL, TRIALS

from .loading import ROWS_COLUMN, find_run_dirs, rollout_files

PARQUET = {"compression": "zstd", "compression_level": 9}


def downsample_trials(trials: pd.DataFrame, every: int) -> pd.DataFrame:
    """Bins of ``every`` consecutive trials: numeric means (NaN-aware), first value otherwise."""
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    t = trials.sort_values(TRIAL, kind="stable").reset_index(drop=True)
    weights = t[ROWS_COLUMN].to_numpy() if ROWS_COLUMN in t else np.ones(len(t), dtype=np.int64)
    b = np.arange(len(t)) // every
    numeric = [c for c in t.columns if c not in (TRIAL, ROWS_COLUMN) and pd.api.types.is_numeric_dtype(t[c])]
    other = [c for c in t.columns if c not in (TRIAL, ROWS_COLUMN, *numeric)]
    g = t.groupby(b, sort=True)
    out = pd.DataFrame({TRIAL: g[TRIAL].first().to_numpy(),
                        ROWS_COLUMN: pd.Series(weights).groupby(b).sum().to_numpy()})
    for c in numeric:
        x = t[c].to_numpy(dtype=float)
        w = np.where(np.isnan(x), 0.0, weights)
        num = pd.Series(np.nan_to_num(x) * w).groupby(b).sum().to_numpy()
        den = pd.Series(w).groupby(b).sum().to_numpy()
        with np.errstate(invalid="ignore", divide="ignore"):
            out[c] = np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)
    for c in other:
        out[c] = g[c].first().to_numpy()
    return out


def _float32(df: pd.DataFrame) -> pd.DataFrame:
    return df.astype({c: np.float32 for c in df.columns if df[c].dtype == np.float64})


def write_small_parquet(df: pd.DataFrame, path: Path) -> None:
    """Lossless; float columns byte-stream-split (each value's bytes grouped by position, so that the
    slowly varying sign and exponent bytes compress), and none of the per-file metadata that the plain
    columns read back without (pandas' and Arrow's schema copies, page statistics): a run's copy is
    ~45% smaller than zstd alone (docs/analysis.md, "Committed copies")."""
    table = pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(None)
    floats = [f.name for f in table.schema if pa.types.is_floating(f.type)]
    pq.write_table(table, path, use_dictionary=[f.name for f in table.schema if f.name not in floats],
                   column_encoding={c: "BYTE_STREAM_SPLIT" for c in floats}, write_statistics=False,
                   store_schema=False, **PARQUET)


def drop_repeated_launch_files(copy_dir: Path) -> list[Path]:
    """Remove the copy's run_config/ config and overrides that are .hydra/'s byte for byte. -> removed."""
    removed = []
    for name in LAUNCH_FILES:
        first, last = copy_dir / FIRST_HYDRA / name, copy_dir / HYDRA / name
        if first.is_file() and last.is_file() and first.read_bytes() == last.read_bytes():
            first.unlink()
            removed.append(first)
    return removed


def restore_launch_files(run_dir: Path) -> None:
    """Put back in run_config/ what a copy kept once, in .hydra/: the folder as the run left it."""
    for name in LAUNCH_FILES:
        first, last = run_dir / FIRST_HYDRA / name, run_dir / HYDRA / name
        if (run_dir / FIRST_HYDRA).is_dir() and not first.is_file() and last.is_file():
            shutil.copyfile(last, first)


def downsample_run(src: Path, dest: Path, every: int = 25, rollouts: str = "last") -> bool:
    """Copy one finished run folder small; False (nothing written) if it is unfinished."""
    try:
        result = json.loads((src / RESULT).read_text())
    except (OSError, ValueError):
        return False
    if "downsampled_every" in result:          # already a copy (restored into outputs/): as it is
        if not (dest / RESULT).is_file():
            shutil.copytree(src, dest, dirs_exist_ok=True)
            drop_repeated_launch_files(dest)
        return True
    try:
        if json.loads((dest / RESULT).read_text()) == {**result, "downsampled_every": every}:
            return True                        # copied before, from this very run
    except (OSError, ValueError):
        pass
    if dest.exists():
        shutil.rmtree(dest)
    (dest / HYDRA).mkdir(parents=True, exist_ok=True)
    for name in ("config.yaml", "overrides.yaml"):
        if (src / HYDRA / name).is_file():
            shutil.copyfile(src / HYDRA / name, dest / HYDRA / name)
    if (src / FIRST_HYDRA).is_dir():   # what run.py compares a finished run against when it skips it
        (dest / FIRST_HYDRA).mkdir(exist_ok=True)
        for name in (*LAUNCH_FILES, IDENTITY):
            if (src / FIRST_HYDRA / name).is_file():
                shutil.copyfile(src / FIRST_HYDRA / name, dest / FIRST_HYDRA / name)
        drop_repeated_launch_files(dest)
    trials = pq.read_table(src / TRIALS).to_pandas()
    write_small_parquet(_float32(downsample_trials(trials, every)), dest / TRIALS)
    files = rollout_files(src)
    keep = {"last": files[-1:], "all": files, "none": []}[rollouts]
    if keep:
        (dest / ROLLOUTS).mkdir(exist_ok=True)
    for _, f in keep:
        write_small_parquet(_float32(pq.read_table(f).to_pandas()), dest / ROLLOUTS / f.name)
        if f.with_suffix(".json").is_file():
            shutil.copyfile(f.with_suffix(".json"), dest / ROLLOUTS / f.with_suffix(".json").name)
    # written last: the copy is complete once it exists
    atomic_write_bytes(dest / RESULT, json.dumps({**result, "downsampled_every": every}, indent=2).encode())
    return True


def downsample_runs(paths, to, every: int = 25, rollouts: str = "last") -> tuple[list[Path], list[Path]]:
    """Every finished run under ``paths`` into ``to``, keeping the path below each given folder
    (e.g. ``paper_icub/cpg=C,object=cube_large,seed=0``). -> (copied, left out as unfinished)."""
    to = Path(to)
    copied, unfinished = [], []
    for p in map(Path, paths):
        for d in find_run_dirs([p]):
            rel = Path(p.name) / d.relative_to(p) if d != p else Path(p.name)
            (copied if downsample_run(d, to / rel, every, rollouts) else unfinished).append(d)
    return copied, unfinished


def restore_runs(reference, outputs) -> list[Path]:
    """Copy each finished reference copy under ``reference`` to the same place under ``outputs``
    where no run folder is yet, so that re-running its sweep skips it (run.py skips any folder with a
    result.json) instead of computing it again — what lets the paper grid span machines whose
    outputs/ do not survive. Existing run folders are never touched. -> the folders written."""
    reference, outputs = Path(reference), Path(outputs)
    written = []
    for d in find_run_dirs([reference]):
        target = outputs / d.relative_to(reference)
        if (d / RESULT).is_file() and not target.exists():
            shutil.copytree(d, target)
            restore_launch_files(target)
            written.append(target)
    return written


def main(argv=None) -> int:
    a = argparse.ArgumentParser(prog="python -m analysis.downsample", description=__doc__.split("\n")[0])
    a.add_argument("paths", nargs="+", help="run or sweep folders (e.g. outputs/multirun/paper_icub)")
    a.add_argument("--to", required=True, help="destination (e.g. results/paper_grid_rad)")
    a.add_argument("--every", type=int, default=25, help="trials per row (25)")
    a.add_argument("--rollouts", choices=("last", "all", "none"), default="last")
    a.add_argument("--restore", action="store_true",
                   help="the other way: copy reference copies in PATHS into --to where no run folder is yet")
    args = a.parse_args(argv)
    missing = [p for p in args.paths if not Path(p).is_dir()]
    if missing:
        print(f"error: no such folder: {', '.join(missing)}", file=sys.stderr)
        return 2
    if args.every < 1:
        print(f"error: --every must be >= 1, got {args.every}", file=sys.stderr)
        return 2
    if args.restore:
        written = [w for p in args.paths for w in restore_runs(p, args.to)]
        print(f"downsample: {len(written)} reference run(s) restored into {args.to}")
        return 0
    copied, unfinished = downsample_runs(args.paths, args.to, args.every, args.rollouts)
    print(f"downsample: {len(copied)} finished run(s) copied to {args.to} (every {args.every} trials)"
          + (f"; {len(unfinished)} unfinished left out: {', '.join(map(str, unfinished))}" if unfinished else ""))
    return 0 if copied or unfinished else 2


if __name__ == "__main__":
    sys.exit(main())
