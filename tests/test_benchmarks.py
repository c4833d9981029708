"""The benchmarks under benchmarks/ still run (a refactor broke one once, unnoticed): each with its
smallest workload, in a subprocess, on the real physics. Their timings are read from the scripts'
output by hand, never asserted here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them

ROOT = Path(__file__).resolve().parents[1]

CASES = {
    "bench_physics": (["--trials", "2"], "ms"),
    "bench_learner": (["--trials", "20", "--cpgs", "S", "H"], "ms"),
    "bench_run_loop": (["--trials", "4", "--rounds", "2"], "run-loop overhead"),
    "bench_analysis": (["--trials", "40"], "load+draw"),
    "bench_checkpoint": (["--trials", "30", "--repeat", "1"], "read npz"),
    "grid_cost": ([str(ROOT / "results" / "friction"), "--seeds", "5"], "runs left"),
    "bench_replay": (["--strides", "30", "--formats", "gif", "--repeat", "1"], "render gif 300 steps"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_benchmark_runs(name, tmp_path):
    args, expect = CASES[name]
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / f"{name}.py"), *args], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert expect in p.stdout, p.stdout[-2000:]


def test_bench_learner_times_the_physics_of_the_engine_it_is_given(tmp_path):
    pytest.importorskip("mujoco")
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_learner.py"), "--trials", "20", "--cpgs", "H",
                        "--set", "physics=mujoco"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "(run_trial on mujoco)" in p.stdout, p.stdout[-2000:]


def test_grid_cost_costs_each_missing_run_at_its_own_cells_mean():
    import pandas as pd
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from grid_cost import remaining

    runs = pd.DataFrame([  # cell (a, S) has seeds 0 and 1 at 100 s and 300 s; cell (b, S) seed 2 at 1000 s
        {"experiment": "e", "hand": "h", "object": "a", "cpg": "S", "seed": 0, "wall_s": 100.0},
        {"experiment": "e", "hand": "h", "object": "a", "cpg": "S", "seed": 1, "wall_s": 300.0},
        {"experiment": "e", "hand": "h", "object": "b", "cpg": "S", "seed": 2, "wall_s": 1000.0},
    ])
    r = remaining(runs, seeds=3).iloc[0]
    assert r["runs_left"] == 1 + 2
    assert r["core_s_left"] == 1 * 200.0 + 2 * 1000.0
    # a sweep of 4 cells, 2 of them with no run yet: each of their 3 seeds at the experiment's mean run
    r = remaining(runs, seeds=3, sweeps={"e": ("h", 4)}).iloc[0]
    assert r["runs_left"] == 1 + 2 + 2 * 3
    assert r["core_s_left"] == 1 * 200.0 + 2 * 1000.0 + 2 * 3 * (1400.0 / 3)


def test_seeds_complete_names_the_seeds_every_hand_has_and_how_far_the_next_one_is():
    import pandas as pd
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from grid_cost import seeds_complete

    def runs(hand, seed, objects):
        return [{"hand": hand, "object": o, "cpg": "S", "seed": seed, "wall_s": 1.0} for o in objects]

    both = runs("dlr", 0, "ab") + runs("icub", 0, "ab")
    assert seeds_complete(pd.DataFrame(both), seeds=1) == "0 (complete)"
    assert seeds_complete(pd.DataFrame(both), seeds=3) == "0"
    partial = both + runs("dlr", 1, "ab") + runs("icub", 1, "a")
    assert seeds_complete(pd.DataFrame(partial), seeds=3) == "0 (seed 1: DLR complete, iCub 1)"
    assert seeds_complete(pd.DataFrame(runs("dlr", 1, "ab")), seeds=2) == "none (seed 1: DLR complete)"


def test_a_sweep_begun_on_one_hand_counts_the_cells_its_experiments_plan():
    """The PyBullet grid with only the DLR/HIT II's seed 0 made is 36 of 360 runs and no seed complete,
    not 36 of 180 with seed 0 complete: the iCub's 36 cells come from its experiment's sweep."""
    import pandas as pd
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from grid_cost import planned_cells, seeds_complete, status_row

    planned = planned_cells(["paper_dlr", "paper_icub"])
    assert planned == {"dlr": 36, "icub": 36}
    made = pd.DataFrame([{"hand": "dlr", "object": f"o{k}", "cpg": c, "seed": 0, "wall_s": 10.0}
                         for k in range(9) for c in "SMCH"])
    assert seeds_complete(made, 5, planned) == "none (seed 0: DLR complete, iCub 0)"
    assert seeds_complete(made, 5) == "0"                               # the cells seen: the DLR's alone
    assert status_row(made, 5, "PyBullet", planned=planned).startswith("| PyBullet | 36 of 360 | none ")


def test_grid_cost_refuses_an_experiment_without_a_file_in_one_line(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "grid_cost.py"), str(ROOT / "results" / "friction"),
                        "--seeds", "5", "--markdown", "PyBullet", "--experiments", "paper_nohand"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.strip() == "grid_cost: --experiments paper_nohand: no conf/experiment/paper_nohand.yaml"
