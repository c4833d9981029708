"""ms per trial through the Gymnasium environments against the bare trial runner, per hand and engine.

    python benchmarks/bench_envs.py [--trials N] [--rounds R]

Three figures per hand and engine, on the small sphere, the same CPG-like targets (bench_physics.py's):
- "trial": Simulation.run_trial alone (the bare engine and trial runner);
- "CPGRotate": one env.step (a whole trial from the CPG's y; here the same targets' trial through the
  env's composition is timed as run_trial plus the CPG, so the figure is env.step on random y);
- "HandRotate": 300 env.step calls, one per control period, the action the targets' outs.
Each cell is the fastest of R rounds; the ratios are to "trial".
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_physics import trajectories  # noqa: E402

import gymnasium  # noqa: E402
import cpg_lab.envs  # noqa: E402,F401

HANDS, ENGINES = ("icub", "dlr"), ("pybullet", "mujoco")


def timed(fn, n: int) -> float:
    t0 = time.perf_counter()
    for k in range(n):
        fn(k)
    return (time.perf_counter() - t0) / n * 1e3


def cell(hand: str, engine: str, n: int) -> dict:
    overrides = [f"hand={hand}", f"physics={engine}"]
    hand_env = gymnasium.make(cpg_lab.envs.HAND_ROTATE, overrides=overrides).unwrapped
    cpg_env = gymnasium.make(cpg_lab.envs.CPG_ROTATE, overrides=overrides).unwrapped
    sim = hand_env.sim
    outs = trajectories(n, sim.steps)
    q_des = [sim.hand.out_to_q_des(o) for o in outs]
    ys = np.random.default_rng(0).uniform(size=(n, cpg_env.action_space.shape[0]))

    def episode(k):
        hand_env.reset()
        for a in 2.0 * outs[k] - 1.0:
            hand_env.step(a)

    figures = {"trial": timed(lambda k: sim.run_trial(q_des[k], sensing="full"), n),
               "CPGRotate": timed(lambda k: cpg_env.step(ys[k]), n),
               "HandRotate": timed(episode, n)}
    hand_env.close(), cpg_env.close()
    return figures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args(argv)
    best: dict = {}
    for _ in range(a.rounds):
        for hand in HANDS:
            for engine in ENGINES:
                for name, ms in cell(hand, engine, a.trials).items():
                    best[hand, engine, name] = min(ms, best.get((hand, engine, name), np.inf))
    print("| hand | engine | trial ms | CPGRotate ms (×) | HandRotate ms a trial (×) |\n|---|---|---|---|---|")
    for hand in HANDS:
        for engine in ENGINES:
            t, c, h = (best[hand, engine, k] for k in ("trial", "CPGRotate", "HandRotate"))
            print(f"| {hand} | {engine} | {t:.1f} | {c:.1f} ({c / t:.2f}×) | {h:.1f} ({h / t:.2f}×) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
