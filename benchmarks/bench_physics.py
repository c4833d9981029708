"""ms per 300-step trial for each hand with an object, next to bare stepSimulation of the same scene.

    python benchmarks/bench_physics.py [--trials N]

"ours" is Simulation.run_trial (PD law + gravity compensation at every sub-step, sensing per control
step). "physics" is the part of that time spent inside stepSimulation, the same calls on the same
scene in the same states: bare stepping of exactly the trial we ran. (Stepping the scene with the
fingers limp instead would be cheaper for the wrong reason: fewer contacts.) The overhead is
ours / physics − 1: the cost of our control and sensing on top of the physics. Fingers follow
CPG-like sines that touch the object.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import compose_config  # noqa: E402
from cpg_lab.sim.simulation import Simulation  # noqa: E402


def trajectories(n: int, steps: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * 0.01
    outs = []
    for _ in range(n):
        nu, phase = rng.uniform(0.5, 6.0), rng.uniform(-3, 3, 4)
        r, c = rng.uniform(0.1, 0.5, 4), rng.uniform(0.2, 1.0, 4)
        outs.append(np.clip(r * (c + np.cos(2 * np.pi * nu * t[:, None] + phase)), 0, 1))
    return outs


def bench(hand: str, obj: str, n: int) -> dict:
    sim = Simulation(compose_config([f"hand={hand}", f"object={obj}"]))
    q_des = [sim.hand.out_to_q_des(o) for o in trajectories(n, sim.steps)]
    sim.run_trial(q_des[0])  # warm-up
    step, clock, inside = sim.client.stepSimulation, time.perf_counter, [0.0]

    def timed_step():
        t = clock()
        step()
        inside[0] += clock() - t

    sim.client.stepSimulation = timed_step  # an instance attribute wins over BulletClient's lookup
    t0 = time.perf_counter()
    contact = 0.0
    for q in q_des:
        contact += 1 - sim.run_trial(q).contact_fractions()["contact.none"]
    ours = (time.perf_counter() - t0) / n * 1e3
    bare = inside[0] / n * 1e3
    sim.close()
    return dict(hand=hand, object=obj, substeps=sim.substeps, dt_ms=sim.physics_dt * 1e3, ours=ours, bare=bare,
                contact=contact / n)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=30)
    args = ap.parse_args()
    print(f"{'hand':5} {'object':15} {'physics step':>12} {'ours ms':>8} {'physics':>8} {'overhead':>8} "
          f"{'contact':>7} {'5000 trials':>11}")
    for hand in ("icub", "dlr"):
        for obj in ("sphere_small", "cube_large"):
            r = bench(hand, obj, args.trials)
            print(f"{r['hand']:5} {r['object']:15} {r['dt_ms']:9.2f} ms {r['ours']:8.1f} {r['bare']:8.1f} "
                  f"{(r['ours'] / r['bare'] - 1) * 100:7.0f}% {r['contact']:7.0%} {r['ours'] * 5000 / 60e3:8.1f} min")


if __name__ == "__main__":
    main()
