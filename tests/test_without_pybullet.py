"""A MuJoCo run needs no PyBullet, and a PyBullet run no MuJoCo (cpg_lab/sim/engines.py imports an
engine only when it is chosen): run.py and the analysis in a subprocess where importing the other
engine fails, as it does where it is not installed."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("mujoco")


def without(tmp_path, *modules: str) -> dict:
    """An environment in which `import <module>` raises ImportError, for each module named."""
    blocker = tmp_path / "blocked"
    blocker.mkdir(exist_ok=True)
    for name in modules:
        package = blocker / name
        package.mkdir(exist_ok=True)
        (package / "__init__.py").write_text(f'raise ImportError("{name} is not installed (blocked by the test)")\n')
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(blocker), str(ROOT)])}


def python(args, cwd, env):
    return subprocess.run([sys.executable, *map(str, args)], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.slow
def test_a_mujoco_run_and_its_analysis_without_pybullet(tmp_path):
    env = without(tmp_path, "pybullet", "pybullet_utils", "pybullet_data")
    assert python(["-c", "import pybullet"], tmp_path, env).returncode != 0
    res = python([ROOT / "run.py", "physics=mujoco", "hand=dlr", "trials=4", "task.steps=60", "checkpoint_every=2",
                  "progress=none"], tmp_path, env)
    assert res.returncode == 0, res.stderr[-3000:]
    [folder] = [p.parent for p in (tmp_path / "outputs" / "runs").rglob("result.json")]
    assert (folder / "rollouts" / "trial_000003.parquet").is_file()
    drawn = python(["-m", "analysis", folder, "--out", tmp_path / "figures"], ROOT, env)
    assert drawn.returncode == 0, drawn.stderr[-3000:]
    assert list((tmp_path / "figures").rglob("*.png"))
    # the analysis builds no simulation: it names the run to watch, which the replay re-simulates on MuJoCo,
    # checks, and then cannot draw (MuJoCo's picture is PyBullet's renderer): one line that says so
    [watch] = [line for line in drawn.stdout.splitlines() if "to watch" in line]
    assert watch.endswith(str(folder)) or str(folder) in watch, watch
    replayed = python(["-m", "cpg_lab.replay", folder], ROOT, env)
    assert replayed.returncode == 2 and "Traceback" not in replayed.stderr, replayed.stderr[-3000:]
    assert "q_des bit for bit" in replayed.stdout and ": matches" in replayed.stdout, replayed.stdout
    last = replayed.stderr.strip().splitlines()
    assert len(last) == 1 and "nothing drawn" in last[0] and "PyBullet's renderer, which is not installed" in last[0]


@pytest.mark.slow
def test_mujoco_missing_is_one_line_naming_the_extra(tmp_path):
    env = without(tmp_path, "mujoco")
    res = python([ROOT / "run.py", "physics=mujoco", "trials=2"], tmp_path, env)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr[-3000:]
    last = res.stderr.strip().splitlines()[-1]
    assert last.startswith("error: physics=mujoco: MuJoCo is not installed") and 'pip install -e ".[mujoco]"' in last
    ran = python([ROOT / "run.py", "trials=2", "task.steps=30", "progress=none"], tmp_path, env)  # PyBullet's runs on
    assert ran.returncode == 0, ran.stderr[-3000:]
    # a MuJoCo run folder given to the replay where MuJoCo is missing: one line naming the extra, exit 2
    made = python([ROOT / "run.py", "physics=mujoco", "trials=2", "task.steps=30", "progress=none",
                   "paths.output_dir=mj"], tmp_path, {**os.environ, "PYTHONPATH": str(ROOT)})
    assert made.returncode == 0, made.stderr[-3000:]
    [folder] = [p.parent for p in (tmp_path / "mj").rglob("result.json")]
    replayed = python(["-m", "cpg_lab.replay", folder], ROOT, env)
    assert replayed.returncode == 2 and "Traceback" not in replayed.stderr, replayed.stderr[-3000:]
    [line] = replayed.stderr.strip().splitlines()
    assert "MuJoCo is not installed" in line and 'pip install -e ".[mujoco]"' in line, line
