"""The run loop's overhead per trial (Hydra composition, logging, trial rows, checkpoints, rollouts,
parquet) next to the physics, and the wall time of `+experiment=smoke`.

    python benchmarks/bench_run_loop.py [--trials N] [--rounds R] [--logger '[tensorboard,mlflow]' [--set KEY=VALUE ...]]

The bare loop and the whole run alternate, R rounds, and each figure is the fastest of its R: on a
shared machine a load that comes and goes would otherwise fall on one of them only. The overhead is
the whole run's time outside Simulation.run_trial less the bare loop's, so that the physics' own
variation (most of either time) does not enter it. With --logger, the whole run goes once more per
round with that logger (and --set's overrides) on, and the loggers' cost is that run's time outside
run_trial less the same without it; their libraries are imported before the rounds (a process pays
that once: printed apart).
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
from cpg_lab.sim.simulation import Simulation  # noqa: E402


class PhysicsClock:
    """Sums the wall time spent inside Simulation.run_trial while it is installed (a timing wrapper
    around the real method: every call still runs the physics)."""

    def __init__(self):
        self.seconds = 0.0
        self.calls = 0

    def __enter__(self):
        inner = self._inner = Simulation.run_trial

        def timed(sim, *args, **kwargs):
            t0 = time.perf_counter()
            try:
                return inner(sim, *args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0
                self.calls += 1
        Simulation.run_trial = timed
        return self

    def __exit__(self, *exc):
        Simulation.run_trial = self._inner


def bare_loop(overrides: list[str], n: int) -> tuple[float, float]:
    """(wall s, s inside run_trial) of n trials of the bare loop: propose, integrate, simulate, learn."""
    exp = Experiment(compose_config(overrides))
    name = exp.train[0]
    sim, x = exp.sims[name], exp.codes[name]
    with PhysicsClock() as clock:
        t0 = time.perf_counter()
        for _ in range(n):
            y = exp.learner.ask(x)
            out = exp.network.trajectory(y, steps=exp.steps, dt=exp.dt)
            exp.learner.tell(sim.reward(sim.run_trial(sim.hand.out_to_q_des(out))))
        bare = time.perf_counter() - t0
    exp.close()
    return bare, clock.seconds


def whole_run(overrides: list[str]) -> tuple[float, float, int]:
    """(wall s, s inside run_trial, run_trial calls) of run_experiment on the same config, every
    output written (an MLflow folder store too: beside the temporary outputs/)."""
    with tempfile.TemporaryDirectory() as tmp, PhysicsClock() as clock:
        cfg = compose_config([*overrides, f"paths.output_dir={Path(tmp) / 'outputs'}"])
        t0 = time.perf_counter()
        run_experiment(cfg, Path(tmp) / "run")
        return time.perf_counter() - t0, clock.seconds, clock.calls


def import_loggers(logger: str) -> float:
    """Import the chosen loggers' libraries (what a run pays once per process); returns the seconds."""
    t0 = time.perf_counter()
    if "tensorboard" in logger:
        import tensorboard.summary.writer.event_file_writer  # noqa: F401
    if "mlflow" in logger:
        import mlflow.tracking  # noqa: F401
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--logger", help="also time the run with this logger on: tensorboard, mlflow, '[tensorboard,mlflow]'")
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="overrides of the run with the logger on")
    a = ap.parse_args()
    n = a.trials
    overrides = [f"trials={n}", "checkpoint_every=50", "progress=none", "hand=dlr"]
    logged_overrides = [*overrides, f"logger={a.logger}", *a.set]
    imported = import_loggers(a.logger) if a.logger else 0.0
    bare, full, logged = [], [], []
    for _ in range(a.rounds):
        bare.append(bare_loop(overrides, n))
        full.append(whole_run(overrides))
        if a.logger:
            logged.append(whole_run(logged_overrides))
    bare_s, full_s = min(w for w, _ in bare), min(w for w, _, _ in full)
    bare_out, full_out = min(w - p for w, p in bare), min(w - p for w, p, _ in full)
    physics, calls = min(p for _, p in bare), full[0][2]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, str(ROOT / "run.py"), "+experiment=smoke", "-m"], cwd=tmp, check=True,
                       capture_output=True)
        smoke = time.perf_counter() - t0

    per = lambda s: s / n * 1e3
    print(f"DLR, small sphere, CPG-H, {n} trials ({calls - n} noise-free rollouts, checkpoint every 50), "
          f"fastest of {a.rounds} rounds:")
    print(f"  physics (run_trial)          {per(physics):7.2f} ms/trial")
    print(f"  bare loop (+ learner, CPG)   {per(bare_s):7.2f} ms/trial, {per(bare_out):5.2f} outside run_trial")
    print(f"  run_experiment (all outputs) {per(full_s):7.2f} ms/trial, {per(full_out):5.2f} outside run_trial")
    extra = full_out - bare_out
    print(f"  run-loop overhead            {per(extra):7.2f} ms/trial = {extra / physics:.1%} of the physics")
    if a.logger:
        logged_s, logged_out = min(w for w, _, _ in logged), min(w - p for w, p, _ in logged)
        cost = logged_out - full_out
        print(f"  logger={a.logger} {' '.join(a.set)}: {per(logged_s):.2f} ms/trial, {per(logged_out):.2f} outside "
              f"run_trial; the loggers' cost {per(cost):+.3f} ms/trial = {cost / full_s:+.2%} of a trial "
              f"(its libraries' import, once per process: {imported:.1f} s)")
    print(f"+experiment=smoke -m (4 runs, subprocess, Hydra start-up included): {smoke:.1f} s wall")


if __name__ == "__main__":
    main()
