"""ms per trial on PyBullet and on MuJoCo, for each hand, side by side in one run.

    python benchmarks/bench_engines.py [--trials N] [--rounds R]

Two figures per hand and engine, on the small sphere (the default object):
- "trial": Simulation.run_trial alone, on CPG-like sines that touch the object (bench_physics.py's);
- "run": whole runs through run_experiment (learner, CPG-H, trial rows, noise-free rollouts,
  checkpoints, parquet) of N and of 2N trials; their difference / N is what one more trial of a run
  costs, everything included but the one-off start (building the simulation: "start s").
Each cell is the fastest of R rounds, the engines alternating within a round, so that the load of a
shared machine falls on both alike. The last column is PyBullet's run time / MuJoCo's.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_physics import trajectories  # noqa: E402
from conftest import compose_config  # noqa: E402
from cpg_lab.app.experiment import run_experiment  # noqa: E402
from cpg_lab.sim.engines import ENGINES, make_simulation  # noqa: E402

HANDS = ("icub", "dlr")


def trial_ms(hand: str, engine: str, n: int) -> tuple[float, float]:
    """(ms per run_trial, the physics step in ms)."""
    sim = make_simulation(compose_config([f"hand={hand}", f"physics={engine}"]))
    q_des = [sim.hand.out_to_q_des(o) for o in trajectories(n, sim.steps)]
    sim.run_trial(q_des[0])  # warm-up
    t0 = time.perf_counter()
    for q in q_des:
        sim.run_trial(q)
    ms = (time.perf_counter() - t0) / n * 1e3
    dt = sim.physics_dt * 1e3
    sim.close()
    return ms, dt


def run_s(hand: str, engine: str, n: int) -> float:
    """Wall time (s) of a whole run of n trials, all outputs written."""
    cfg = compose_config([f"hand={hand}", f"physics={engine}", f"trials={n}", "checkpoint_every=50",
                          "progress=none"])
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_experiment(cfg, Path(tmp) / "run")
        return time.perf_counter() - t0


def start_s(hand: str, engine: str) -> float:
    t0 = time.perf_counter()
    make_simulation(compose_config([f"hand={hand}", f"physics={engine}"])).close()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    best: dict[tuple[str, str, str], float] = {}
    step: dict[tuple[str, str], float] = {}
    for _ in range(args.rounds):
        for hand in HANDS:
            for engine in ENGINES:
                ms, step[hand, engine] = trial_ms(hand, engine, max(args.trials // 3, 1))
                best[hand, engine, "trial"] = min(best.get((hand, engine, "trial"), ms), ms)
                ms = (run_s(hand, engine, 2 * args.trials) - run_s(hand, engine, args.trials)) / args.trials * 1e3
                best[hand, engine, "run"] = min(best.get((hand, engine, "run"), ms), ms)
                s = start_s(hand, engine)
                best[hand, engine, "start"] = min(best.get((hand, engine, "start"), s), s)
    print(f"{'hand':5} {'engine':9} {'physics step':>12} {'trial ms':>9} {'run ms/trial':>12} {'start s':>7} "
          f"{'5000 trials':>11} {'PyBullet / this':>15}")
    for hand in HANDS:
        for engine in ENGINES:
            run = best[hand, engine, "run"]
            print(f"{hand:5} {engine:9} {step[hand, engine]:9.2f} ms {best[hand, engine, 'trial']:9.1f} {run:12.1f} "
                  f"{best[hand, engine, 'start']:7.2f} {run * 5000 / 60e3:7.1f} min "
                  f"{best[hand, 'pybullet', 'run'] / run:14.1f}×")


if __name__ == "__main__":
    main()
