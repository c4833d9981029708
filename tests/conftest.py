"""Shared fixtures: the real Hydra composition of conf/, and simulations built from it."""
from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cpg_lab.config.schema import register_configs

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
HANDS = ("icub", "dlr")
OBJECTS = tuple(sorted(p.stem for p in (CONF / "object").glob("*.yaml")))


def compose_config(overrides=(), config_name: str = "config"):
    """conf/config.yaml composed with overrides, as run.py would (hydra node left out)."""
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=list(overrides))
    OmegaConf.set_struct(cfg, False)
    return cfg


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
