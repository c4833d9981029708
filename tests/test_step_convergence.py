"""scripts/step_convergence.py: a run's last rollout run again at finer MuJoCo steps and on PyBullet."""
from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

_spec = importlib.util.spec_from_file_location("step_convergence", ROOT / "scripts" / "step_convergence.py")
sc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sc)

CMA_RUN = ROOT / "results/baselines/baselines_cma_es/hand=dlr,object=cube_large,seed=0"
PPO_RUN = ROOT / "results/baselines/ppo/hand=dlr,object=sphere_small,seed=2"
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def test_a_run_is_composed_from_its_own_overrides_without_launcher_or_paths():
    assert sc.run_overrides(CMA_RUN) == ["hand=dlr", "object=cube_large", "seed=0", "+experiment=baselines_cma_es"]


def test_at_the_runs_own_step_its_rollout_turns_the_object_as_recorded():
    row = sc.converge(CMA_RUN)
    # the committed copy keeps q_des as float32: the same trial to within that rounding
    assert row["step_1"] == pytest.approx(row["recorded"], rel=1e-4)
    assert row["hand"] == "dlr" and row["object"] == "cube_large" and row["index_hz"] > 0
    assert row["resolved"] == (abs(row["change_at_quarter"]) <= sc.RESOLVED)
    assert "closed_loop_1" not in row   # a CPG's commands do not depend on what it observes


@pytest.mark.skipif(not HAVE_SB3, reason='needs the [baselines] extra: pip install -e ".[baselines]"')
def test_a_policy_run_closed_loop_at_its_own_step_is_its_recorded_episode():
    row = sc.converge(PPO_RUN)
    assert row["closed_loop_1"] == pytest.approx(row["recorded"], rel=1e-4)
    assert row["step_1"] == pytest.approx(row["recorded"], rel=1e-4)
    # at a finer step the engine is another one: the episode is not the same, bit for bit
    assert row["closed_loop_0.25"] != row["closed_loop_1"] and np.isfinite(row["closed_loop_pybullet"])
    change = (abs(row["closed_loop_0.25"]) - abs(row["closed_loop_1"])) / abs(row["closed_loop_1"])
    assert row["closed_loop_change_at_quarter"] == pytest.approx(change)
    assert row["closed_loop_resolved"] == (abs(change) <= sc.RESOLVED)


@pytest.mark.parametrize("run, said", [
    (ROOT / "results/paper_grid_rad/paper_dlr/cpg=H,object=sphere_large,seed=0", "a pybullet run"),
    (ROOT / "results", "neither a PPO run's result.json nor a run's overrides.yaml"),
    (ROOT / "results/baselines/ppo/hand=dlr,object=cube_large,seed=0", "no rollout (for a PPO run: python -m"),
])
def test_a_run_it_cannot_check_is_one_line_and_exit_2(run, said):
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "step_convergence.py"), str(run)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2 and said in res.stderr and res.stderr.strip().count("\n") == 0, res.stderr
