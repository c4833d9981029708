"""Shared fixtures: the real Hydra composition of conf/, and simulations built from it."""
from __future__ import annotations

from pathlib import Path

import pytest

from cpg_lab.config.compose import CONF, compose_config  # noqa: F401 - the tests import them from here

ROOT = Path(__file__).resolve().parents[1]
HANDS = ("icub", "dlr")
OBJECTS = tuple(sorted(p.stem for p in (CONF / "object").glob("*.yaml")))


@pytest.fixture
def make_config():
    return compose_config


@pytest.fixture
def make_sim():
    from cpg_lab.sim.simulation import Simulation
    made = []

    def make(*overrides):
        sim = Simulation(compose_config(overrides))
        made.append(sim)
        return sim
    yield make
    for sim in made:
        sim.close()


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
