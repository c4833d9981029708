"""Shared fixtures: the real Hydra composition of conf/, simulations built from it, and a real smoke sweep."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cpg_lab.config.compose import CONF, compose_config  # noqa: F401 - the tests import them from here

ROOT = Path(__file__).resolve().parents[1]
HANDS = ("icub", "dlr")
OBJECTS = tuple(sorted(p.stem for p in (CONF / "object").glob("*.yaml")))
REPRODUCTION = ROOT / "docs" / "reproduction.md"


def reproduction_prose() -> str:
    """docs/reproduction.md with its line breaks and runs of spaces as single spaces (prose wraps anywhere)."""
    return " ".join(REPRODUCTION.read_text(encoding="utf-8").split())


@pytest.fixture
def make_config():
    return compose_config


@pytest.fixture
def make_sim():
    from cpg_lab.sim.engines import make_simulation
    made = []

    def make(*overrides):
        sim = make_simulation(compose_config(overrides))
        made.append(sim)
        return sim
    yield make
    for sim in made:
        sim.close()


@pytest.fixture(scope="session")
def smoke(tmp_path_factory):
    """The smoke sweep made by run.py (`+experiment=smoke -m seed=0,1`: iCub, small sphere and large
    cube, CPG-S and CPG-H, 6 trials of 60 steps, trials 0 and 5 rolled out), plus an interrupted run: a
    copy of a finished one (cube_large, CPG-H, as seed 2) without its result.json, as a kill leaves it."""
    cwd = tmp_path_factory.mktemp("smoke")
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), "+experiment=smoke", "-m", "seed=0,1"],
                         cwd=cwd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    sweep = cwd / "outputs" / "multirun" / "smoke"
    done = sweep / "cpg=H,object=cube_large,seed=1"
    shutil.copytree(done, sweep / "cpg=H,object=cube_large,seed=2")
    for f in (".hydra/config.yaml", "run_config/config.yaml", "run_config/identity.yaml"):
        cfg = sweep / "cpg=H,object=cube_large,seed=2" / f
        cfg.write_text(cfg.read_text().replace("seed: 1", "seed: 2"))
    (sweep / "cpg=H,object=cube_large,seed=2" / "result.json").unlink()
    return sweep


def at_trial(monkeypatch, number: int, action) -> None:
    """`action()` runs as trial `number` of a run starts (cpg_lab.app.experiment.Experiment.trial), and the
    trial then runs unless `action` raises: an interruption at a known trial. `monkeypatch.undo()` ends it."""
    from cpg_lab.app.experiment import Experiment
    real_trial = Experiment.trial

    def trial(self, t):
        if t == number:
            action()
        return real_trial(self, t)
    monkeypatch.setattr(Experiment, "trial", trial)


def interrupt() -> None:
    raise KeyboardInterrupt
