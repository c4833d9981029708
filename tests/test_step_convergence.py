"""scripts/step_convergence.py: a run's last rollout run again at finer MuJoCo steps and on PyBullet."""
from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

from conftest import ROOT

_spec = importlib.util.spec_from_file_location("step_convergence", ROOT / "scripts" / "step_convergence.py")
sc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sc)

CMA_RUN = ROOT / "results/baselines/baselines_cma_es/hand=dlr,object=cube_large,seed=0"


def test_a_run_is_composed_from_its_own_overrides_without_launcher_or_paths():
    assert sc.run_overrides(CMA_RUN) == ["hand=dlr", "object=cube_large", "seed=0", "+experiment=baselines_cma_es"]


def test_at_the_runs_own_step_its_rollout_turns_the_object_as_recorded():
    row = sc.converge(CMA_RUN)
    # the committed copy keeps q_des as float32: the same trial to within that rounding
    assert row["step_1"] == pytest.approx(row["recorded"], rel=1e-4)
    assert row["hand"] == "dlr" and row["object"] == "cube_large" and row["index_hz"] > 0
    assert row["resolved"] == (abs(row["change_at_quarter"]) <= sc.RESOLVED)


@pytest.mark.parametrize("run, said", [
    (ROOT / "results/paper_grid_rad/paper_dlr/cpg=H,object=sphere_large,seed=0", "a pybullet run"),
    (ROOT / "results", "neither a PPO run's result.json nor a run's overrides.yaml"),
    (ROOT / "results/baselines/ppo/hand=dlr,object=cube_large,seed=0", "no rollout (for a PPO run: python -m"),
])
def test_a_run_it_cannot_check_is_one_line_and_exit_2(run, said):
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "step_convergence.py"), str(run)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2 and said in res.stderr and res.stderr.strip().count("\n") == 0, res.stderr
