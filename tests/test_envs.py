"""cpg_lab.envs against gymnasium's own checker on both engines, and CPGRotate-v0's trials against run.py's:
the same learner driving the environment earns run.py's rewards bit for bit."""
from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env

import cpg_lab.envs  # noqa: F401 - registers the environments
from cpg_lab.config.errors import ConfigError
from cpg_lab.learners.base import build_learner

from conftest import ROOT

ENGINES = ["physics=pybullet", "physics=mujoco"]


@pytest.mark.parametrize("engine", ENGINES)
def test_cpg_rotate_passes_gymnasiums_checker(engine):
    env = gymnasium.make(cpg_lab.envs.CPG_ROTATE, overrides=["hand=dlr", engine])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker's advice on float64 and [0, 1] bounds: y is both
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("engine", ENGINES)
def test_hand_rotate_passes_gymnasiums_checker_render_included(engine):
    env = gymnasium.make(cpg_lab.envs.HAND_ROTATE, overrides=["hand=dlr", engine], render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker's advice on an unbounded observation space
        check_env(env.unwrapped)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    image = env.render()
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8 and image.std() > 10  # a scene, not a blank
    env.close()


def cpg_targets(env) -> np.ndarray:
    """A trial's q_des from a CPG-H trajectory, its outs on a grid of 2^-20 so that the action a = 2 out − 1
    maps back to the same out exactly."""
    from cpg_lab.cpg.network import CPGNetwork
    from cpg_lab.records import DOF_SLOTS
    net = CPGNetwork.from_config(env.unwrapped.cfg.cpg, DOF_SLOTS)
    y = np.random.default_rng(5).uniform(size=net.n_outputs)
    out = net.trajectory(y, steps=env.unwrapped.steps, dt=float(env.unwrapped.cfg.controller.control_dt))
    return np.round(out * 2.0 ** 20) / 2.0 ** 20


@pytest.mark.parametrize("engine", ENGINES)
def test_an_episode_at_the_joint_level_is_the_trial_run_py_runs(engine):
    env = gymnasium.make(cpg_lab.envs.HAND_ROTATE, overrides=["hand=dlr", engine])
    out = cpg_targets(env)
    sim = env.unwrapped.sim
    record = sim.run_trial(sim.hand.out_to_q_des(out))
    obs, _ = env.reset(seed=0)
    total, qs = 0.0, []
    for k in range(len(out)):
        obs, reward, terminated, truncated, info = env.step(2.0 * out[k] - 1.0)
        total += reward
        qs.append(obs[:4])
        assert terminated == (k == len(out) - 1) and not truncated
    assert info["trial_reward"] == sim.reward(record) and total == pytest.approx(sim.reward(record), abs=1e-12)
    assert np.array_equal(np.array(qs), record.q.astype(np.float32))
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(4))
    env.close()


@pytest.mark.parametrize("engine", ENGINES)
def test_the_same_seed_and_action_give_the_same_episode(engine):
    env = gymnasium.make(cpg_lab.envs.CPG_ROTATE, overrides=["hand=dlr", engine])
    y = np.random.default_rng(3).uniform(size=env.action_space.shape)
    first = [env.reset(seed=1)[0], *env.step(y)[:2]]
    second = [env.reset(seed=1)[0], *env.step(y)[:2]]
    assert np.array_equal(first[0], second[0]) and first[2] == second[2] and first[2] > 0
    env.close()


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["actor_critic", "cma_es"])
def test_a_learner_driving_the_environment_earns_run_pys_trials(learner, tmp_path):
    overrides = ["hand=dlr", f"learner={learner}", "trials=12", "seed=3"]
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), *overrides, "progress=none",
                          f"paths.output_dir={tmp_path}"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    run_rewards = pd.read_parquet(next(tmp_path.rglob("trials.parquet")))["reward"].to_numpy()
    env = gymnasium.make(cpg_lab.envs.CPG_ROTATE, overrides=overrides)
    cfg = env.unwrapped.cfg
    agent = build_learner(cfg.learner, env.action_space.shape[0], env.observation_space.shape[0], 12, 3)
    obs, _ = env.reset(seed=3)
    rewards = []
    for _ in range(12):
        _, r, terminated, _, _ = env.step(agent.ask(obs))
        agent.tell(r)
        rewards.append(r)
        assert terminated
        obs, _ = env.reset()
    env.close()
    assert np.array_equal(np.array(rewards), run_rewards)


def test_an_action_outside_the_space_is_clipped_and_a_nan_is_refused():
    env = gymnasium.make(cpg_lab.envs.CPG_ROTATE, overrides=["hand=dlr"])
    env.reset(seed=0)
    y = np.random.default_rng(0).uniform(-0.5, 1.5, env.action_space.shape)
    assert env.step(y)[1] == env.step(np.clip(y, 0, 1))[1]
    with pytest.raises(ValueError, match=r"^step 2: the action holds NaN"):
        env.step(np.full(env.action_space.shape, np.nan))
    env.close()


def test_hand_rotate_clips_an_action_outside_the_space_and_refuses_a_nan():
    env = gymnasium.make(cpg_lab.envs.HAND_ROTATE, overrides=["hand=dlr"])
    env.reset(seed=0)
    inside = env.step(np.array([1.0, -1.0, 0.5, 0.0]))[0]
    env.reset(seed=0)
    assert np.array_equal(env.step(np.array([3.0, -7.0, 0.5, 0.0]))[0], inside)
    with pytest.raises(ValueError, match=r"^step 1: the action holds NaN"):
        env.step(np.array([np.nan, 0, 0, 0]))
    env.close()


@pytest.mark.parametrize("env_id", [cpg_lab.envs.CPG_ROTATE, cpg_lab.envs.HAND_ROTATE])
@pytest.mark.parametrize("kwargs, said", [
    (dict(overrides=["hand.sise=2"]), ["hand.sise", "scale"]),
    (dict(overrides=["physics=bullet"]), ["physics/bullet", "valid: mujoco, pybullet"]),
    (dict(overrides=["hand=dlr"], frame_skip=2), ["no keyword frame_skip", "valid: overrides, render_mode"]),
    (dict(overrides="hand=dlr"), ["a list of Hydra overrides"]),
])
def test_a_bad_override_keyword_or_engine_is_one_line_naming_what_is_valid(env_id, kwargs, said):
    with pytest.raises(ConfigError) as err:
        gymnasium.make(env_id, **kwargs)
    assert all(s in str(err.value) for s in said) and "\n" not in str(err.value), str(err.value)
