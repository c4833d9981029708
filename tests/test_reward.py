"""The normalised reward (Sect. 2) on real small runs: real Hydra composition, PyBullet, CPG and
actor-critic (docs/cpg_and_learner.md, "The reward")."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, compose_config
from cpg_lab.app.experiment import Experiment
from cpg_lab.model.reward import REWARD_UNITS

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them

SMALL = ["hand=dlr", "object=sphere_large", "cpg=C", "task.steps=150", "trials=8"]
TRIALS = 8


def learn(*overrides):
    """TRIALS learning trials of a small real run: its rows (trials.parquet's), its learner and the
    learner's input x (the object's code)."""
    exp = Experiment(compose_config([*SMALL, *overrides]))
    try:
        rows = [exp.trial(t) for t in range(TRIALS)]
    finally:
        for sim in exp.sims.values():
            sim.close()
    return rows, exp.learner, np.asarray(exp.codes["sphere_large"], dtype=float)


def column(rows, key):
    return np.array([row[key] for row in rows])


@pytest.fixture(scope="module")
def by_unit():
    return {unit: learn(f"task.reward_unit={unit}") for unit in REWARD_UNITS}


def test_each_unit_is_the_rotation_over_its_divisor(by_unit):
    duration = 150 * 0.01
    divisors = {"rad": 1.0, "turn": 2 * math.pi, "rad_per_s": duration}
    assert set(divisors) == set(REWARD_UNITS)
    for unit, (rows, _, _) in by_unit.items():
        rotation = np.abs(column(rows, "rotation"))
        assert rotation.max() > 0.05, "the test needs the hand to turn the object"
        np.testing.assert_allclose(column(rows, "reward"), rotation / divisors[unit], rtol=1e-15, atol=0)
    # The first trial is the same proposal whatever the unit (the learner has not learnt yet)
    assert len({rows[0]["rotation"] for rows, _, _ in by_unit.values()}) == 1


def test_td_is_the_normalised_reward_minus_the_critic(by_unit):
    """TD = R − E (Eq 6) with R the normalised value; the critic then moved by η_E·TD·x (Eq 7) — so
    the critic has learnt the normalised reward, not the radians."""
    rows, learner, x = by_unit["turn"]
    reward, evaluation, td = column(rows, "reward"), column(rows, "evaluation"), column(rows, "td")
    np.testing.assert_array_equal(td, reward - evaluation)
    assert evaluation[0] == 0.0 and td[0] == reward[0] == abs(rows[0]["rotation"]) / (2 * math.pi)
    # one object, one input code x: the critic's weights are Σ η_E TD_t x, and E_t = w_t · x
    np.testing.assert_allclose(learner.critic_weights, learner.eta_critic * td.sum() * x, rtol=1e-12)
    rad_rows = by_unit["rad"][0]
    assert column(rad_rows, "td")[0] == pytest.approx(2 * math.pi * td[0], rel=1e-12)


def test_reward_scale_is_the_actor_rate_bit_for_bit():
    """R' = k R with k = 0.5 (a power of two: every product below is exact). With the critic starting at
    0 (learner.init.critic zeros), by induction w'_E = k w_E, E' = k E, TD' = k TD (Eqs 6-7, η_E unchanged),
    and Eq 8's step η_A·TD' = (k η_A)·TD: the actor, hence every proposal and every rotation, is the same
    as at reward scale 1 with learner.eta_actor × k, bit for bit; rewards, E, TD and critic are × k."""
    k = 0.5
    eta = float(compose_config(SMALL).learner.eta_actor)
    scaled, scaled_learner, _ = learn(f"task.reward_scale={k}")
    faster, faster_learner, _ = learn(f"learner.eta_actor={eta * k!r}")
    plain, plain_learner, _ = learn()
    assert np.abs(column(scaled, "rotation")).max() > 0.05
    np.testing.assert_array_equal(column(scaled, "rotation"), column(faster, "rotation"))
    for key in ("reward", "evaluation", "td"):
        np.testing.assert_array_equal(column(scaled, key), k * column(faster, key))
    np.testing.assert_array_equal(scaled_learner.actor_weights, faster_learner.actor_weights)
    np.testing.assert_array_equal(scaled_learner.critic_weights, k * faster_learner.critic_weights)
    # and the scale does act: at scale 1 with the same rate the actor ends elsewhere
    assert not np.array_equal(plain_learner.actor_weights, scaled_learner.actor_weights)
    assert not np.array_equal(column(plain, "rotation"), column(scaled, "rotation"))


def test_unknown_reward_unit_is_one_line_before_any_trial(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), "task.reward_unit=degrees", "trials=2",
                          "task.steps=20"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr[-2000:]
    lines = [line for line in res.stderr.splitlines()  # PyBullet's banner aside
             if line.strip() and not line.startswith("pybullet build time")]
    assert lines == ["error: task.reward_unit='degrees': use one of rad, turn, rad_per_s"], res.stderr[-2000:]
    assert not list(tmp_path.rglob("trials.parquet")) and not list(tmp_path.rglob("checkpoint.npz"))
