"""The PPO baseline (cpg_lab/baselines/ppo.py, docs/baselines.md): where the `[baselines]` extra is
installed, a few episodes for real, the same seed giving the same trials, a finished run refused;
where it is not, one line naming the extra."""
from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from cpg_lab import records
from cpg_lab.config.errors import ConfigError

HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


@pytest.mark.skipif(HAVE_SB3, reason="the [baselines] extra is installed")
def test_without_the_extra_the_baseline_is_one_line_naming_it(tmp_path):
    res = subprocess.run([sys.executable, "-m", "cpg_lab.baselines.ppo", "--out", str(tmp_path / "run"), "hand=dlr"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert 'pip install -e ".[baselines]"' in res.stderr and not (tmp_path / "run").exists()


@pytest.mark.slow
@pytest.mark.skipif(not HAVE_SB3, reason='needs the [baselines] extra: pip install -e ".[baselines]"')
def test_ppo_learns_a_few_trials_the_same_way_twice_and_keeps_a_finished_run(tmp_path):
    from cpg_lab.baselines import ppo
    overrides = ["hand=dlr", "physics=mujoco"]
    first = ppo.train(overrides, seed=1, trials=4, out=tmp_path / "a", n_steps=256)
    second = ppo.train(overrides, seed=1, trials=4, out=tmp_path / "b", n_steps=256)
    a = pd.read_parquet(tmp_path / "a" / records.TRIALS)
    b = pd.read_parquet(tmp_path / "b" / records.TRIALS)
    assert len(a) == 4 and np.array_equal(a[records.REWARD], b[records.REWARD]) and (a[records.REWARD] >= 0).all()
    assert first["final_reward"] == second["final_reward"] == a[records.REWARD].iloc[-1]  # 5% of 4: the last
    assert json.loads((tmp_path / "a" / records.RESULT).read_text())["learner"] == "ppo"
    # the policy is kept, learned the same way twice, and acts on a normalised observation
    import gymnasium
    from stable_baselines3 import PPO
    pa, pb = (PPO.load(tmp_path / d / ppo.POLICY, device="cpu").policy.state_dict() for d in "ab")
    assert pa.keys() == pb.keys() and all(np.array_equal(pa[k].numpy(), pb[k].numpy()) for k in pa)
    norm = np.load(tmp_path / "a" / ppo.NORMALISER)
    env = gymnasium.make("cpg_lab/HandRotate-v0", overrides=overrides)
    obs, _ = env.reset(seed=1)
    assert norm["obs_mean"].shape == obs.shape and (norm["obs_var"] > 0).all()
    x = np.clip((obs - norm["obs_mean"]) / np.sqrt(norm["obs_var"] + norm["epsilon"]), -norm["clip_obs"], norm["clip_obs"])
    action, _ = PPO.load(tmp_path / "a" / ppo.POLICY, device="cpu").predict(x, deterministic=True)
    assert action.shape == env.action_space.shape and np.isfinite(action).all()
    env.close()
    # its noise-free episode, written as a CPG run's rollout: the episode's q_des run again as one trial
    # turned the object the same (last_episode checks it bit for bit), and the reward is the task's
    path = ppo.write_last_episode(tmp_path / "a")
    assert path == tmp_path / "a" / records.ROLLOUTS / "trial_000003.parquet"
    frame, reward = ppo.last_episode(tmp_path / "a")
    assert pd.read_parquet(path).equals(frame) and len(frame) == env.unwrapped.steps
    assert {records.dof_column("out", s) for s in records.DOF_SLOTS} <= set(frame.columns)
    assert frame[[records.dof_column("out", s) for s in records.DOF_SLOTS]].to_numpy().min() >= 0.0
    assert reward >= 0 and records.CONTACT in frame
    # closed loop on the run's own overrides it is the same episode; overrides given instead reach the engine
    angle = float(frame[records.OBJECT_ANGLE].iloc[-1])
    assert ppo.closed_loop_rotation(tmp_path / "a") == pytest.approx(angle, rel=1e-6, abs=1e-6)
    assert np.isfinite(ppo.closed_loop_rotation(tmp_path / "a", ["hand=dlr", "physics=pybullet"]))
    with pytest.raises(ConfigError, match="not a finished PPO run"):
        ppo.last_episode(tmp_path)
    with pytest.raises(ConfigError, match="a finished run"):
        ppo.train(overrides, seed=1, trials=4, out=tmp_path / "a")


def test_the_ppo_sweep_keeps_each_finished_run_as_it_ends_and_skips_it_again(tmp_path):
    """scripts/baselines_ppo.sh with a stand-in for Python that finishes one run and fails the next: the
    finished one is in REF at once (an interrupted sweep keeps it), the failed one is not; run again, only
    the runs not in REF are asked for."""
    import os
    from conftest import ROOT
    log, stub, ref = tmp_path / "calls", tmp_path / "python", tmp_path / "ref"
    seen = tmp_path / "seen"   # what REF holds while a later run goes on
    stub.write_text(f'#!/bin/sh\necho "$@" >> {log}\nout=$4\nmkdir -p "$out"\n'
                    f'case "$out" in *cube_large*) ls {ref} >> {seen}; exit 1 ;; esac\n'
                    'echo "{}" > "$out/result.json"\n')
    stub.chmod(0o755)
    env = {**os.environ, "SEEDS": "0", "JOBS": "1", "PYTHON": str(stub), "OUTPUT_DIR": str(tmp_path / "out")}
    script = str(ROOT / "scripts" / "baselines_ppo.sh")
    assert subprocess.run(["bash", script, str(ref)], env=env, timeout=60).returncode == 0
    first = log.read_text().splitlines()
    assert len(first) == 4 and all(c.startswith("-m cpg_lab.baselines.ppo --out ") for c in first)
    kept = sorted(p.name for p in ref.iterdir())
    assert kept == ["hand=dlr,object=sphere_small,seed=0", "hand=icub,object=sphere_small,seed=0"]
    assert all((ref / k / records.RESULT).is_file() for k in kept)
    # icub: sphere_small, then cube_large (fails); dlr the same: each failing run saw the runs before it kept
    assert seen.read_text().split() == [kept[1], *kept]
    log.unlink()
    assert subprocess.run(["bash", script, str(ref)], env=env, timeout=60).returncode == 0
    again = log.read_text().splitlines()
    assert sorted(c.split()[3].rsplit("/", 1)[1] for c in again) == [
        "hand=dlr,object=cube_large,seed=0", "hand=icub,object=cube_large,seed=0"]
