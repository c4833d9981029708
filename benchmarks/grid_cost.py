"""What a finished sweep cost: per experiment × hand, runs, core-hours, seconds per run, and the wall
time on N cores — from the runs' own result.json (``wall_time_s``: the run's time in its trial loop,
summed over resumes), so it also reads the small reference copies committed under analysis/reference/.

    python benchmarks/grid_cost.py analysis/reference/paper_grid [--cores 2]

The wall time on N cores is the core-hours / N: what the sweep takes with N jobs in parallel and
nothing else on the machine (the runs' times were measured with both cores busy).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab.app.outputs import RESULT  # noqa: E402


def run_costs(paths) -> pd.DataFrame:
    rows = []
    for base in map(Path, paths):
        for f in sorted(base.rglob(RESULT)):
            r = json.loads(f.read_text())
            rows.append({"experiment": f.parent.parent.name, "hand": r.get("hand"), "cpg": r.get("cpg"),
                         "seed": r.get("seed"), "trials": r.get("trials"), "wall_s": r.get("wall_time_s")})
    return pd.DataFrame(rows)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("paths", nargs="+")
    p.add_argument("--cores", type=int, default=2)
    a = p.parse_args()
    c = run_costs(a.paths)
    if c.empty:
        print(f"grid_cost: no {RESULT} under {' '.join(a.paths)}", file=sys.stderr)
        return 2
    c = c.dropna(subset=["wall_s"])
    print(f"{'experiment':<22}{'hand':<6}{'seeds':<8}{'runs':>5}{'core-h':>8}{'min s':>7}{'median s':>9}"
          f"{'max s':>7}{f'wall h on {a.cores}':>13}")
    for (exp, hand), g in list(c.groupby(["experiment", "hand"])) + [(("all", ""), c)]:
        w = g["wall_s"].to_numpy(dtype=float)
        seeds = ",".join(str(s) for s in sorted(g["seed"].unique()))
        print(f"{exp:<22}{hand:<6}{seeds:<8}{len(w):>5}{w.sum() / 3600:>8.2f}{w.min():>7.0f}"
              f"{np.median(w):>9.0f}{w.max():>7.0f}{w.sum() / 3600 / a.cores:>13.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
