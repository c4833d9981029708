"""Every PyBullet client a run makes is disconnected — as PyBullet itself reports — however the run ends
(cpg_lab/sim/engine.py, closed_on_failure; run_experiment's try/finally): it finishes, a trial raises,
the physics diverges, SIGTERM stops it, an object fails to build after another was built, the
checkpoint in its folder is corrupt. Real PyBullet, real runs (in this process, to see the clients)."""
from __future__ import annotations

import os
import signal

import pybullet
import pytest

from conftest import at_trial, compose_config
from cpg_lab.app import experiment
from cpg_lab.app.outputs import CHECKPOINT
from cpg_lab.app.stops import RunStopped
from cpg_lab.config.errors import ConfigError
from cpg_lab.sim import pybullet_engine
from cpg_lab.sim.diverged import PhysicsDiverged

SHORT = ["trials=3", "task.steps=30", "checkpoint_every=2", "cpg=C"]


@pytest.fixture
def clients(monkeypatch):
    """Every PyBullet client a Simulation makes while the test runs, held: a client dropped by the run
    is then not disconnected by its garbage collection, only by being closed."""
    made = []

    def recording(*args, **kwargs):
        client = real(*args, **kwargs)
        made.append(client)
        return client
    real = pybullet_engine.make_client
    monkeypatch.setattr(pybullet_engine, "make_client", recording)
    return made


def connected(made) -> list[int]:
    """The ids of the clients PyBullet still counts as connected."""
    return [c._client for c in made if pybullet.getConnectionInfo(physicsClientId=c._client)["isConnected"]]


def two_objects_the_second_unbuildable():
    cfg = compose_config(SHORT)
    refused = compose_config(["object=cube_small", "object.hinge_damping=1.0"]).object  # dt·c/I far past 0.5
    cfg.curriculum.objects = {"sphere_small": cfg.object.copy(), "cube_small": refused}
    return cfg


def test_a_finished_run(tmp_path, clients):
    experiment.run_experiment(compose_config(SHORT), tmp_path / "run")
    assert len(clients) == 1 and connected(clients) == []


def test_a_trial_that_raises(tmp_path, clients, monkeypatch):
    def fail():
        raise RuntimeError("a trial failed")
    at_trial(monkeypatch, 1, fail)
    with pytest.raises(RuntimeError, match="a trial failed"):
        experiment.run_experiment(compose_config(SHORT), tmp_path / "run")
    assert len(clients) == 1 and connected(clients) == []


def test_physics_that_diverges(tmp_path, clients):
    with pytest.raises(PhysicsDiverged, match="trial 0: physics diverged"):  # the iCub needs 4 sub-steps
        experiment.run_experiment(compose_config([*SHORT, "physics.pybullet.substeps.icub=1"]), tmp_path / "run")
    assert len(clients) == 1 and connected(clients) == []


def test_a_sigterm_stop(tmp_path, clients, monkeypatch):
    at_trial(monkeypatch, 1, lambda: os.kill(os.getpid(), signal.SIGTERM))
    with pytest.raises(RunStopped, match="stopped by SIGTERM after trial 2 of 3"):
        experiment.run_experiment(compose_config(SHORT), tmp_path / "run")
    assert len(clients) == 1 and connected(clients) == []
    assert (tmp_path / "run" / CHECKPOINT).is_file()


def test_an_object_that_fails_to_build_after_another(tmp_path, clients):
    with pytest.raises(ConfigError, match="object.hinge_damping=1.0"):
        experiment.run_experiment(two_objects_the_second_unbuildable(), tmp_path / "run")
    assert len(clients) == 2 and connected(clients) == []  # the first built, the second's made


def test_a_corrupt_checkpoint(tmp_path, clients):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / CHECKPOINT).write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="is corrupt"):
        experiment.run_experiment(compose_config(SHORT), tmp_path / "run")
    assert len(clients) == 1 and connected(clients) == []
