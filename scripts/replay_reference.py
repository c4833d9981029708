"""python scripts/replay_reference.py ROOT... [--jobs N]: every run folder under ROOT whose last rollout
carries its parameters, replayed under today's code (python -m cpg_lab.replay's check, docs/replay.md).

Prints one line per root — runs replayed, how many match (out and q_des bit for bit at the record's
precision, the object's angle within cpg_lab.replay.ANGLE_TOLERANCE), the largest angle difference —
and every run that does not match; exits 1 if any does not. A refactor proves itself with it on the
committed grids, e.g. ``python scripts/replay_reference.py results/paper_grid_rad``."""
from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab import records  # noqa: E402
from cpg_lab.replay import FROM_PARAMETERS, ReplayError, replay  # noqa: E402


def run_folders(root: Path) -> list[Path]:
    return sorted(p.parent.parent for p in root.rglob(f"{records.HYDRA}/config.yaml"))


def check(run_dir: Path) -> tuple[str, bool | None, float, str]:
    """(folder, matches — None where it cannot be replayed from parameters —, angle error, the line)."""
    try:
        rep = replay(run_dir)
    except ReplayError as err:
        return str(run_dir), None, float("nan"), str(err)
    if rep.source != FROM_PARAMETERS:
        return str(run_dir), None, float("nan"), rep.note()
    return str(run_dir), rep.matches, rep.angle_error, rep.verdict()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("roots", nargs="+", type=Path)
    p.add_argument("--jobs", type=int, default=1)
    a = p.parse_args()
    bad = 0
    for root in a.roots:
        folders = run_folders(root)
        with ProcessPoolExecutor(a.jobs) as pool:
            results = list(pool.map(check, folders, chunksize=4))
        replayed = [r for r in results if r[1] is not None]
        wrong = [r for r in replayed if not r[1]]
        worst = max((r[2] for r in replayed), default=float("nan"))
        print(f"{root}: {len(replayed)} of {len(folders)} runs replayed from their parameters, "
              f"{len(replayed) - len(wrong)} match; largest angle difference {worst:.3g} rad")
        for r in wrong:
            print(f"  {r[3]}")
        bad += len(wrong)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
