"""The run loop's overhead per trial (Hydra composition, logging, trial rows, checkpoints, rollouts,
parquet) next to the physics, and the wall time of `+experiment=smoke`.

    python benchmarks/bench_run_loop.py [--trials N] [--rounds R]

The bare loop and the whole run alternate, R rounds, and each figure is the fastest of its R: on a
shared machine a load that comes and goes would otherwise fall on one of them only.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from cpg_lab.config.compose import compose_config  # noqa: E402
from cpg_lab.app.experiment import Experiment, run_experiment  # noqa: E402


def bare_loop(overrides: list[str], n: int) -> tuple[float, float]:
    """(wall s, s inside run_trial) of n trials of the bare loop: propose, integrate, simulate, learn."""
    exp = Experiment(compose_config(overrides))
    name = exp.train[0]
    sim, x = exp.sims[name], exp.codes[name]
    t0 = time.perf_counter()
    physics = 0.0
    for _ in range(n):
        y = exp.learner.ask(x)
        out = exp.network.trajectory(y, steps=exp.steps, dt=exp.dt)
        t1 = time.perf_counter()
        rec = sim.run_trial(sim.hand.out_to_q_des(out))
        physics += time.perf_counter() - t1
        exp.learner.tell(sim.reward(rec))
    bare = time.perf_counter() - t0
    exp.close()
    return bare, physics


def whole_run(overrides: list[str]) -> float:
    """Wall s of run_experiment on the same config, every output written."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_experiment(compose_config(overrides), Path(tmp) / "run")
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    n = a.trials
    overrides = [f"trials={n}", "checkpoint_every=50", "progress=none", "hand=dlr"]
    bares, physics, fulls = [], [], []
    for _ in range(a.rounds):
        b, p = bare_loop(overrides, n)
        bares.append(b)
        physics.append(p)
        fulls.append(whole_run(overrides))
    bare, phys, full = min(bares), min(physics), min(fulls)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, str(ROOT / "run.py"), "+experiment=smoke", "-m"], cwd=tmp, check=True,
                       capture_output=True)
        smoke = time.perf_counter() - t0

    per = lambda s: s / n * 1e3
    print(f"DLR, small sphere, CPG-H, {n} trials (2 noise-free rollouts, checkpoint every 50), "
          f"fastest of {a.rounds} rounds:")
    print(f"  physics (run_trial)          {per(phys):7.2f} ms/trial")
    print(f"  bare loop (+ learner, CPG)   {per(bare):7.2f} ms/trial")
    print(f"  run_experiment (all outputs) {per(full):7.2f} ms/trial")
    extra = full - bare - 2 * phys / n  # the two rollouts are extra physics, not overhead
    print(f"  run-loop overhead            {per(extra):7.2f} ms/trial = {extra / phys:.1%} of the physics")
    print(f"+experiment=smoke -m (4 runs, subprocess, Hydra start-up included): {smoke:.1f} s wall")

if __name__ == "__main__":
    main()
