"""ms per learning trial for each hand, the full physics model against the default one, side by side.

    python benchmarks/bench_physics.py [--trials N]

A trial here is `Experiment.trial`: the learner proposes, the CPG integrates, `Simulation.run_trial`
runs the PD law at every physics sub-step, the learner learns, the trial's row is made — everything a
run does per trial but the periodic writes (benchmarks/bench_run_loop.py measures those). The two
models (`+experiment=full_physics` and the defaults, docs/physics.md) run interleaved, trial by trial,
so that both share the machine's load, and the ratio is taken from the paired times. "physics" is the
time inside stepSimulation during the default model's trials; "sim overhead" is run_trial's time over
it (our control and sensing on top of Bullet), "trial overhead" the whole trial's.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import compose_config  # noqa: E402
from cpg_lab.app.experiment import Experiment  # noqa: E402

MODELS = {"full": ["+experiment=full_physics"], "default": []}


def trajectories(n: int, steps: int, seed: int = 0) -> list[np.ndarray]:
    """CPG-like outs (Eq 11's form) that touch the object: the workload of the physics study too."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * 0.01
    outs = []
    for _ in range(n):
        nu, phase = rng.uniform(0.5, 6.0), rng.uniform(-3, 3, 4)
        r, c = rng.uniform(0.1, 0.5, 4), rng.uniform(0.2, 1.0, 4)
        outs.append(np.clip(r * (c + np.cos(2 * np.pi * nu * t[:, None] + phase)), 0, 1))
    return outs


class Timed:
    """Wraps a callable and adds up the time spent in it."""

    def __init__(self, fn):
        self.fn, self.total = fn, 0.0

    def __call__(self, *args, **kwargs):
        t = time.perf_counter()
        out = self.fn(*args, **kwargs)
        self.total += time.perf_counter() - t
        return out


def bench(hand: str, obj: str, n: int) -> dict:
    exps = {m: Experiment(compose_config([f"hand={hand}", f"object={obj}", "trials=5000", *ov]))
            for m, ov in MODELS.items()}
    for exp in exps.values():
        exp.trial(0)  # warm-up
    sim = exps["default"].sims[obj]
    client = sim.engine.client
    step = client.stepSimulation = Timed(client.stepSimulation)  # an instance attribute wins
    run_trial = sim.run_trial = Timed(sim.run_trial)
    times = {m: [] for m in exps}
    for k in range(1, n + 1):
        for m, exp in exps.items():
            t = time.perf_counter()
            exp.trial(k)
            times[m].append(time.perf_counter() - t)
    for exp in exps.values():
        exp.close()
    full, new = np.array(times["full"]), np.array(times["default"])
    return dict(hand=hand, object=obj, full=full.mean() * 1e3, new=new.mean() * 1e3,
                ratio=float(np.median(full / new)), physics=step.total / n * 1e3,
                sim_overhead=run_trial.total / step.total - 1, trial_overhead=new.sum() / step.total - 1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=40)
    args = ap.parse_args()
    print(f"{'hand':5} {'object':13} {'full ms':>8} {'default ms':>10} {'ratio':>6} {'physics ms':>10} "
          f"{'sim overhead':>12} {'trial overhead':>14} {'5000 trials':>11}")
    for hand in ("icub", "dlr"):
        for obj in ("sphere_small", "cube_large"):
            r = bench(hand, obj, args.trials)
            print(f"{r['hand']:5} {r['object']:13} {r['full']:8.1f} {r['new']:10.1f} {r['ratio']:5.2f}× "
                  f"{r['physics']:10.1f} {r['sim_overhead']:11.0%} {r['trial_overhead']:13.0%} "
                  f"{r['new'] * 5000 / 60e3:7.1f} min")


if __name__ == "__main__":
    main()
