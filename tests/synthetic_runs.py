"""Write synthetic run folders exactly per docs/architecture.md "Outputs".

Used by tests/test_analysis.py and benchmarks/bench_analysis.py (``python tests/synthetic_runs.py
OUT_DIR`` writes a sweep). results/ holds real runs, not these.

The numbers are made up (learning curves that rise towards the paper's final rewards,
oscillator-like rollouts around the object) but every file, column name and config key is
the contract's: ``.hydra/config.yaml`` (via OmegaConf.save), ``.hydra/overrides.yaml``,
``run.log``, ``trials.parquet``, ``rollouts/trial_NNNNNN.parquet``, ``result.json``.
"""

from __future__ import annotations

import json
import zlib
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from cpg_lab.records import TRIAL_OBJECT

SLOTS = ("FE_I", "AA_I", "FE_T", "ROT_T")
SIZES_M = {"small": 0.028, "medium": 0.032, "large": 0.036}
SHAPES = ("sphere", "cylinder", "cube")
CPGS = ("S", "M", "C", "H")
RANGES_DEG = {
    "icub": {"FE_I": (0, 90), "AA_I": (-15, 15), "FE_T": (0, 90), "ROT_T": (0, 130)},
    "dlr": {"FE_I": (0, 90), "AA_I": (-15, 15), "FE_T": (0, 90), "ROT_T": (-15, 15)},
}
# CPG outputs as the network names them (cpg_lab.cpg.network output_names)
CPG_PARAMS = {
    "S": ["S.nu", "S.R1", "S.C1"],
    "M": ["M.nu", "M.R1", "M.R2", "M.C1", "M.C2", "M.phi12"],
    "C": ["C.nu"] + [f"C.R{i}" for i in range(1, 5)] + [f"C.C{i}" for i in range(1, 5)]
    + ["C.phi12", "C.phi13", "C.phi34"],
}
CPG_PARAMS["H"] = CPG_PARAMS["C"] + CPG_PARAMS["M"][1:] + CPG_PARAMS["S"][1:]

# rough final rewards (the paper's Tables 3/4 orders of magnitude)
_BASE = {"icub": 4.0, "dlr": 0.9}
_CPG_GAIN = {"S": 0.75, "M": 0.9, "C": 1.0, "H": 1.1}


def _stable(*parts) -> int:
    return zlib.crc32("|".join(map(str, parts)).encode())


def _final_target(hand: str, shape: str, size: str, cpg: str, seed: int) -> float:
    size_drop = {"small": 1.0, "medium": 0.92, "large": 0.8}[size] if hand == "icub" else 1.0
    shape_f = {"sphere": 1.0, "cylinder": 0.95, "cube": 0.9}[shape]
    rng = np.random.default_rng(_stable(hand, shape, size, cpg, seed))
    return _BASE[hand] * size_drop * shape_f * _CPG_GAIN.get(cpg, 1.0) * (1 + 0.05 * rng.standard_normal())


def make_trials(hand, shape, size, cpg, seed, n_trials, rng) -> pd.DataFrame:
    t = np.arange(n_trials)
    final = _final_target(hand, shape, size, cpg, seed)
    tau = max(n_trials / (6 if cpg == "H" else 4), 1.0)
    mean = final * (1 - np.exp(-t / tau))
    reward = np.abs(mean + 0.15 * final * rng.standard_normal(n_trials)).astype(np.float32)
    noise = np.where(t < 0.6 * n_trials, 0.5 - 0.45 * t / max(0.6 * n_trials, 1), 0.05)
    evaluation = (mean * 0.98).astype(np.float32)
    cols = {
        "trial": t.astype(np.int64),
        "reward": reward,
        "rotation": reward,
        "td": (reward - evaluation).astype(np.float32),
        "evaluation": evaluation,
        "noise": noise.astype(np.float32),
    }
    if cpg == "H":
        drift = rng.dirichlet([1.0, 1.0, 1.0])
        frac = 1 - np.exp(-t / tau)
        for k, g in zip(("C", "M", "S"), drift):
            cols[f"gate.{k}"] = np.clip(0.5 + (g - 1 / 3) * 1.5 * frac
                                        + 0.05 * rng.standard_normal(n_trials), 0, 1).astype(np.float32)
    for p in CPG_PARAMS.get(cpg, []):
        cols[p] = rng.uniform(0, 1, n_trials).astype(np.float32)
    fr = rng.dirichlet([2, 3, 1, 1], n_trials).astype(np.float32)
    for j, k in enumerate(("none", "index", "thumb", "both")):
        cols[f"contact.{k}"] = fr[:, j]
    df = pd.DataFrame(cols)
    df[TRIAL_OBJECT] = f"{shape}_{size}"
    return df


def make_rollout(hand, shape, size, rng, steps=300, dt=0.01, nu=5.5) -> pd.DataFrame:
    t = np.arange(steps) * dt
    radius = SIZES_M[size]
    cols = {"step": np.arange(steps), "t": t}
    phase_off = {"FE_I": 0.0, "AA_I": 0.7, "FE_T": math.pi, "ROT_T": 1.9}
    r = 0.43 * (1 - np.exp(-np.arange(steps) / 15.0))
    c = 1.27 * (1 - np.exp(-np.arange(steps) / 15.0))
    for s in SLOTS:
        theta = 2 * math.pi * nu * t + phase_off[s]
        out = np.clip(r * (c + np.cos(theta)), 0, 1)
        lo, hi = (math.radians(v) for v in RANGES_DEG.get(hand, RANGES_DEG["icub"])[s])
        q_des = lo + out * (hi - lo)
        q = np.empty(steps)
        q[0] = lo if lo >= 0 else 0.0
        for i in range(1, steps):  # first-order lag ~30 ms
            q[i] = q[i - 1] + (q_des[i] - q[i - 1]) * dt / 0.03
        cols[f"out.{s}"] = out
        cols[f"q_des.{s}"] = q_des
        cols[f"q.{s}"] = q + 0.002 * rng.standard_normal(steps)
        cols[f"torque.{s}"] = 0.3 * (q_des - q)
    ang_i = 2 * math.pi * nu * t
    d_i = radius + 0.004 + 0.006 * np.cos(ang_i)
    d_t = radius + 0.004 + 0.006 * np.cos(ang_i + math.pi)
    tips = {
        "index": (d_i * np.cos(0.3 * np.sin(ang_i)), d_i * np.sin(0.3 * np.sin(ang_i)), 0.004 * np.sin(ang_i)),
        "thumb": (-d_t * np.cos(0.3 * np.sin(ang_i)), d_t * np.sin(0.3 * np.cos(ang_i)), 0.004 * np.cos(ang_i)),
    }
    for f, (x, y, z) in tips.items():
        cols[f"tip.{f}.x"], cols[f"tip.{f}.y"], cols[f"tip.{f}.z"] = x, y, z
    ci = d_i < radius + 0.001
    ct = d_t < radius + 0.001
    cols["contact"] = (ci.astype(np.int64) + 2 * ct.astype(np.int64))
    cols["force.index"] = np.where(ci, 5.0, 0.0)
    cols["force.thumb"] = np.where(ct, 4.0, 0.0)
    cols["object_angle"] = np.cumsum(0.01 * (ci | ct))
    return pd.DataFrame({k: v.astype(np.float32) if v.dtype == np.float64 else v for k, v in cols.items()})


def write_run(run_dir, hand="icub", shape="sphere", size="small", cpg="H", seed=0, n_trials=200,
              rollout_trials=None, finished=True, size_as="metres", learner="actor_critic",
              extra_overrides=(), rng=None, hand_cfg=None, object_cfg=None, cpg_cfg=None, physics_cfg=None,
              task_cfg=None, rewards=None,
              final_reward_eval=None,
              curriculum=None, held_out=None, eval_rewards=None, eval_every=0) -> Path:
    """Write one run folder; returns its path.

    ``hand_cfg``: optional dict merged into the saved ``hand`` config, e.g.
    ``{"scale": 1.62, "thumb": {"opposition": "fixed"}}`` (without it the config is as before);
    ``object_cfg`` and ``cpg_cfg`` likewise for ``object`` and ``cpg``, e.g. ``{"hinge_damping": 1e-3}``,
    ``{"initial_phase": "locked"}``; ``physics_cfg`` and ``task_cfg`` add a ``physics`` and a ``task``
    config, e.g. ``{"engine": "mujoco"}``, ``{"reward_unit": "turn"}``.
    ``rewards``: the per-trial rewards to write (length ``n_trials``) instead of the made-up curve.
    ``final_reward_eval``: a per-object run's noise-free reward at the last trial (result.json's
    ``final_reward_eval`` / ``final_reward_eval_by_object``; ``reward_eval`` on evaluation rows,
    rising linearly to it).
    ``curriculum``: object names (``shape_size``) of a run trained across objects
    (``+experiment=across_objects``): config ``curriculum.objects`` / ``held_out`` (``cfg.object``
    stays the placeholder), a per-trial ``trial_object`` drawn from the trained ones, ``reward_eval`` and
    ``reward_eval.<object>`` on evaluation rows (trial 0, every ``eval_every``, the last), rising
    linearly to ``eval_rewards[object]`` at the last trial, and result.json as cpg_lab/app/experiment.py
    writes it. No rollouts unless ``rollout_trials`` is given (then per object, rollouts/<object>/).
    """
    run_dir = Path(run_dir)
    (run_dir / ".hydra").mkdir(parents=True, exist_ok=True)
    rng = rng if rng is not None else np.random.default_rng(_stable(hand, shape, size, cpg, seed, 'run'))
    name = f"{shape}_{size}"
    obj = {"name": name, "shape": shape,
           "size": size if size_as == "label" else SIZES_M[size]}
    cfg = {
        "hand": {"name": hand, "thumb": {"opposition": "active" if hand == "icub" else "fixed"}},
        "object": obj,
        "cpg": {"name": cpg},
        "learner": {"name": learner},
        "seed": seed,
        "trials": n_trials,
    }
    if curriculum:
        cfg["curriculum"] = {"held_out": held_out, "objects": {
            n: {"name": n, "shape": n.split("_")[0], "size": SIZES_M[n.split("_")[1]]} for n in curriculum}}
        cfg["eval_every"] = eval_every
    if (physics_cfg or {}).get("engine", "pybullet") == "pybullet":   # PyBullet's own settings, as conf/ sets them
        cfg["physics"] = {"engine": "pybullet", "pybullet": {"substeps": {"icub": 4, "dlr": 2}, "solver_iterations": 50}}
    cfg = OmegaConf.create(cfg)
    for group, extra in (("hand", hand_cfg), ("object", object_cfg), ("cpg", cpg_cfg), ("physics", physics_cfg),
                         ("task", task_cfg)):
        if extra:
            cfg[group] = OmegaConf.merge(cfg.get(group) or {}, extra)
    OmegaConf.save(cfg, run_dir / ".hydra" / "config.yaml")
    overrides = [f"hand={hand}", f"object={name}", f"cpg={cpg}", f"seed={seed}", f"trials={n_trials}",
                 *extra_overrides]
    if curriculum:
        overrides = ["+experiment=across_objects", f"hand={hand}", f"cpg={cpg}", f"seed={seed}",
                     f"trials={n_trials}", f"curriculum.held_out={held_out}", *extra_overrides]
    OmegaConf.save(OmegaConf.create(overrides), run_dir / ".hydra" / "overrides.yaml")
    (run_dir / "run.log").write_text(f"synthetic run {hand} {name} {cpg} seed={seed}\n")
    written = n_trials if finished else max(n_trials // 2, 1)
    trials = make_trials(hand, shape, size, cpg, seed, n_trials, rng)
    if rewards is not None:
        trials["reward"] = trials["rotation"] = np.asarray(rewards, dtype=float)
    ev_rows = (trials["trial"] == 0) | (trials["trial"] == n_trials - 1)
    if eval_every:
        ev_rows |= (trials["trial"] + 1) % eval_every == 0
    ramp = (trials["trial"] + 1) / n_trials
    by_object = None
    if curriculum:
        trained = [n for n in curriculum if n != held_out]
        eval_rewards = eval_rewards or {n: _final_target(hand, n.split("_")[0], n.split("_")[1], cpg, seed)
                                        for n in curriculum}
        trials[TRIAL_OBJECT] = np.asarray(trained)[rng.integers(len(trained), size=n_trials)]
        for n in curriculum:
            trials[f"reward_eval.{n}"] = np.where(ev_rows, eval_rewards[n] * ramp, np.nan)
        trials["reward_eval"] = np.where(ev_rows, np.mean([eval_rewards[n] for n in trained]) * ramp, np.nan)
        by_object = {n: float(eval_rewards[n]) for n in curriculum}
    elif final_reward_eval is not None:
        trials["reward_eval"] = np.where(ev_rows, final_reward_eval * ramp, np.nan)
        by_object = {name: float(final_reward_eval)}
    trials = trials.iloc[:written]
    trials.to_parquet(run_dir / "trials.parquet", index=False)
    if rollout_trials is None:
        rollout_trials = [] if curriculum else [0, written - 1]
    (run_dir / "rollouts").mkdir(exist_ok=True)
    for tr in rollout_trials:
        if tr < written:
            for sub in (curriculum or [None]):
                folder = run_dir / "rollouts" / (sub or "")
                folder.mkdir(exist_ok=True)
                make_rollout(hand, shape, size, rng).to_parquet(folder / f"trial_{tr:06d}.parquet",
                                                                index=False)
    if finished:
        k = max(1, math.ceil(0.05 * n_trials))
        res = {"final_reward": float(trials["reward"].iloc[-k:].mean()),
               "final_reward_eval": float(trials["evaluation"].iloc[-1]),
               "trials": n_trials, "wall_time_s": 1.0}
        if by_object is not None:
            res["final_reward_eval"] = float(trials["reward_eval"].iloc[-1])
            res.update(final_reward_eval_by_object=by_object,
                       trained_on=[n for n in by_object if n != held_out], held_out=held_out,
                       hand=hand, object=name, cpg=cpg, learner=learner, seed=seed)
        (run_dir / "result.json").write_text(json.dumps(res))
    return run_dir


def write_sweep(root, hands=("icub",), shapes=SHAPES, sizes=tuple(SIZES_M), cpgs=CPGS, seeds=(0, 1),
                n_trials=200, unfinished=(), **kw) -> list[Path]:
    """A Hydra-multirun-like folder: root/multirun.yaml and numbered job folders root/0, root/1, ...

    ``unfinished``: job numbers written as interrupted (half the trials, no result.json).
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    (root / "multirun.yaml").write_text("# synthetic sweep\n")
    paths, job = [], 0
    for hand in hands:
        for size in sizes:
            for shape in shapes:
                for cpg in cpgs:
                    for seed in seeds:
                        paths.append(write_run(root / str(job), hand, shape, size, cpg, seed, n_trials,
                                               finished=job not in unfinished, **kw))
                        job += 1
    return paths


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: python tests/synthetic_runs.py OUT_DIR")
    write_sweep(sys.argv[1])
    print(f"wrote synthetic runs under {sys.argv[1]}")
