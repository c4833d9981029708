"""Time to load and draw everything for a synthesised 72-run × 5000-trial sweep (target < 60 s).

    python benchmarks/bench_analysis.py [--keep DIR] [--trials N]

Synthesises iCub × 9 objects × 4 CPGs × 2 seeds (72 runs, 2 rollouts each) with
tests/synthetic_runs.py, then times analysis.load_runs and analysis.draw_all and prints the figures.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import synthetic_runs  # noqa: E402

import analysis  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--keep", help="write the sweep here (kept) instead of a temporary folder")
    p.add_argument("--trials", type=int, default=5000)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(a.keep or tmp) / "sweep"
        t0 = time.perf_counter()
        paths = synthetic_runs.write_sweep(root, hands=("icub",), seeds=(0, 1), n_trials=a.trials)
        t_write = time.perf_counter() - t0
        t0 = time.perf_counter()
        runs = analysis.load_runs([root], quiet=True)
        t_load = time.perf_counter() - t0
        t0 = time.perf_counter()
        done = analysis.draw_all(runs, root / "figures", quiet=True)
        t_draw = time.perf_counter() - t0
        files = [f for v in done.values() for f in v["files"]]
        for f in files:
            print(f"  {f.relative_to(root)}")
        print(f"runs {len(paths)}, trials rows {len(runs.trials)}, figures/tables {len(done)}, "
              f"files {len(files)}")
        print(f"synthesise {t_write:.1f} s | load {t_load:.2f} s | draw {t_draw:.1f} s | "
              f"load+draw {t_load + t_draw:.1f} s (target < 60 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
