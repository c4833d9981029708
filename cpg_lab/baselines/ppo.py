"""PPO on `cpg_lab/HandRotate-v0` with the settings docs/baselines.md fixed before its runs.

    python -m cpg_lab.baselines.ppo --out DIR [--seed 0] [--trials 5000] hand=dlr object=sphere_small physics=mujoco
    python -m cpg_lab.baselines.ppo --rollout DIR     # its noise-free last episode, as a CPG run's rollout

Writes DIR/trials.parquet (one row per episode = trial: `trial`, `reward`, the episode's return, which
is the trial's reward), the learned policy and its observation normaliser (DIR/policy.zip,
DIR/normaliser.npz) and, last, DIR/result.json (the final reward over the last 5% of trials, as
Tables 3 and 4 read it). A finished DIR is never run again; an unfinished one starts again from trial 0
(stable-baselines3 keeps no state a run could resume from bit for bit). Bad input: one line, exit 2.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from cpg_lab import records
from cpg_lab.config.errors import ConfigError

# docs/baselines.md: SB3's PPO defaults, written out so that a change of SB3's defaults cannot move them,
# and VecNormalize on observations and rewards (RL Baselines3 Zoo's `normalize: true` for MuJoCo tasks).
PPO_SETTINGS = dict(learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10, gamma=0.99, gae_lambda=0.95,
                    clip_range=0.2, ent_coef=0.0, vf_coef=0.5, max_grad_norm=0.5)
NET_ARCH = [64, 64]
EXTRA = 'pip install -e ".[baselines]"'
POLICY, NORMALISER = "policy.zip", "normaliser.npz"   # beside trials.parquet, written before result.json


def _sb3():
    try:
        import stable_baselines3
        import torch
    except ImportError as err:
        raise ConfigError(f"the PPO baseline needs stable-baselines3 and torch ({err}): {EXTRA}") from None
    return stable_baselines3, torch


def train(overrides, seed: int, trials: int, out: Path, n_steps: int | None = None) -> dict:
    """PPO for `trials` episodes of HandRotate-v0 under `overrides`; the run's files in `out`."""
    sb3, torch = _sb3()
    import gymnasium
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import cpg_lab.envs  # noqa: F401 - registers the environments

    if (out / records.RESULT).exists():
        raise ConfigError(f"{out}: a finished run (its {records.RESULT}); choose another --out")
    torch.set_num_threads(1)  # one thread: the same sums in the same order, run after run
    env = gymnasium.make(cpg_lab.envs.HAND_ROTATE, overrides=list(overrides))
    steps = env.unwrapped.steps
    venv = VecNormalize(DummyVecEnv([lambda: env]), norm_obs=True, norm_reward=True, gamma=PPO_SETTINGS["gamma"])
    venv.seed(seed)
    rewards: list[float] = []

    class Episodes(BaseCallback):
        """Each finished episode's trial reward; stops after `trials` of them."""

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    rewards.append(float(info["trial_reward"]))
            return len(rewards) < trials

    settings = dict(PPO_SETTINGS, n_steps=n_steps or PPO_SETTINGS["n_steps"])
    model = sb3.PPO("MlpPolicy", venv, seed=seed, policy_kwargs=dict(net_arch=NET_ARCH), device="cpu", verbose=0,
                    **settings)
    start = time.time()
    model.learn(total_timesteps=trials * steps + settings["n_steps"], callback=Episodes())
    keep_policy(out, model, venv)
    venv.close()
    return write_run(out, rewards[:trials], seed, overrides,
                     {"settings": {**settings, "net_arch": NET_ARCH}, "stable_baselines3": sb3.__version__,
                      "torch": torch.__version__, "wall_time_s": time.time() - start})


def keep_policy(out: Path, model, venv) -> None:
    """The learned policy (SB3's own file, `PPO.load(POLICY)`) and the observation normaliser it acts
    through (NORMALISER: VecNormalize's running mean and variance, its clip and epsilon), so that what
    PPO learned can be run again without learning it again."""
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / POLICY)
    np.savez(out / NORMALISER, obs_mean=venv.obs_rms.mean, obs_var=venv.obs_rms.var,
             clip_obs=np.float64(venv.clip_obs), epsilon=np.float64(venv.epsilon))


def normalised(obs: np.ndarray, norm) -> np.ndarray:
    """The observation as the policy learned to read it: VecNormalize's (obs − mean) / √(var + ε), clipped."""
    return np.clip((obs - norm["obs_mean"]) / np.sqrt(norm["obs_var"] + norm["epsilon"]),
                   -norm["clip_obs"], norm["clip_obs"])


def _policy_episode(run_dir: Path, overrides=None):
    """The kept policy's noise-free episode (its mean actions, from the run's seed) on `overrides` (the
    run's own by default): the environment (open), the normalised outputs it sent and the last info."""
    sb3, _torch = _sb3()
    import gymnasium

    import cpg_lab.envs

    run_dir = Path(run_dir)
    result = records.read_result(run_dir)
    if result is None or result.get("learner") != "ppo":
        raise ConfigError(f"{run_dir}: not a finished PPO run (no result.json whose learner is ppo)")
    if not (run_dir / POLICY).is_file() or not (run_dir / NORMALISER).is_file():
        raise ConfigError(f"{run_dir}: no {POLICY} and {NORMALISER} (a PPO run made before they were kept)")
    model = sb3.PPO.load(run_dir / POLICY, device="cpu")
    norm = np.load(run_dir / NORMALISER)
    env = gymnasium.make(cpg_lab.envs.HAND_ROTATE,
                         overrides=list(result["overrides"] if overrides is None else overrides))
    try:
        obs, _ = env.reset(seed=int(result["seed"]))
        outs, done, info = [], False, {}
        while not done:
            action, _ = model.predict(normalised(obs, norm), deterministic=True)
            action = np.clip(action, -1.0, 1.0)
            outs.append((action.astype(np.float64) + 1.0) / 2.0)
            obs, _reward, done, _truncated, info = env.step(action)
    except BaseException:
        env.close()
        raise
    return env, np.array(outs), info


def closed_loop_rotation(run_dir: Path, overrides=None) -> float:
    """The object's rotation (rad) over the kept policy's noise-free episode, the policy acting on what
    it observes, on `overrides` (the run's own by default; e.g. with a finer physics step)."""
    env, _outs, info = _policy_episode(run_dir, overrides)
    env.close()
    return float(info["object_angle"])


def last_episode(run_dir: Path) -> tuple[pd.DataFrame, float]:
    """The kept policy's noise-free episode as a rollout file's columns (cpg_lab/rollout.py), with the
    episode's reward. The episode's q_des, run again as one trial from the same start state, must give
    the same rotation bit for bit: the same engine steps (checked)."""
    from cpg_lab.rollout import rollout_columns

    env, out, info = _policy_episode(run_dir)
    try:
        sim, steps = env.unwrapped.sim, env.unwrapped.steps
        record = sim.run_trial(sim.hand.out_to_q_des(out), sensing="full")
        if record.rotation != info["object_angle"]:
            raise RuntimeError(f"{run_dir}: the episode's q_des run as a trial turned {record.rotation!r} rad, "
                               f"the episode {info['object_angle']!r}")
        dt = records.control_step(env.unwrapped.cfg)
        return pd.DataFrame(rollout_columns(out, record, steps, dt)), sim.reward(record)
    finally:
        env.close()


def write_last_episode(run_dir: Path) -> Path:
    """rollouts/trial_<last>.parquet of a finished PPO run: last_episode's columns."""
    from cpg_lab.app.outputs import write_parquet
    frame, _reward = last_episode(run_dir)
    trials = int(records.read_result(Path(run_dir))["trials"])
    path = Path(run_dir) / records.ROLLOUTS / f"trial_{trials - 1:06d}.parquet"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_parquet(path, frame)
    return path


def write_run(out: Path, rewards, seed: int, overrides, extra: dict | None = None) -> dict:
    """A PPO run's folder as analysis/baselines.py reads it: trials.parquet (a row per episode), then
    result.json (learner "ppo", the seed, the overrides, the final reward over the last 5% of trials)."""
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame({records.TRIAL: np.arange(len(rewards)), records.REWARD: np.asarray(rewards, dtype=float)}).to_parquet(
        out / records.TRIALS, index=False)
    result = {"final_reward": records.final_reward(np.asarray(rewards, dtype=float)), "trials": len(rewards),
              "learner": "ppo", "seed": int(seed), "overrides": list(overrides), **(extra or {})}
    records.atomic_write_bytes(out / records.RESULT, (json.dumps(result, indent=1) + "\n").encode())
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cpg_lab.baselines.ppo", description=__doc__.split("\n\n")[0])
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, as run.py's (hand=dlr object=cube_large ...)")
    ap.add_argument("--out", type=Path, help="the run's folder (required unless --rollout)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--trials", type=int, default=5000)
    ap.add_argument("--rollout", type=Path, metavar="RUN",
                    help="write a finished run's noise-free last episode as rollouts/trial_<last>.parquet")
    a = ap.parse_args(argv)
    try:
        if a.rollout is not None:
            print(f"ppo: {write_last_episode(a.rollout)}")
            return 0
        if a.out is None:
            raise ConfigError("--out DIR: where the run is written (or --rollout RUN for a finished run's episode)")
        if a.trials < 1:
            raise ConfigError(f"--trials {a.trials}: must be at least 1")
        result = train(a.overrides, a.seed, a.trials, a.out)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"ppo: {result['trials']} trials, final reward {result['final_reward']:.4g}, in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
