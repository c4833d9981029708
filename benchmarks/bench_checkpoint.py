"""Checkpoint write and read time at a given trial count: the old pickle against checkpoint.npz.

    python benchmarks/bench_checkpoint.py [--trials 5000] [--repeat 5]

The rows have the columns of a real run (the default run: iCub, small sphere, CPG-H), with numbers
drawn at random (the time depends on their count, not their values); the learner states are real,
after `trials` asks and tells on a reward without physics. "write" is what the run loop does every
`checkpoint_every` trials: trials.parquet, then the checkpoint, to disk (the pickle's run loop made
its frame from every trial's dict; today's folds the last `checkpoint_every` dicts into the frame of
the trials before them, and the checkpoint holds the parquet bytes just made for trials.parquet);
"read" is the checkpoint from disk to what the run loop resumes from, the trials and a loaded learner
(CMA-ES: the old format unpickles its optimisers, the new one writes their attributes onto fresh ones).
"""
from __future__ import annotations

import argparse
import math
import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from cpg_lab.app.experiment import Experiment, identity  # noqa: E402
from cpg_lab.app.outputs import RunFolder, atomic_write_bytes, parquet_bytes  # noqa: E402
from cpg_lab.app.trials import Trials  # noqa: E402
from cpg_lab.config.compose import compose_config  # noqa: E402


def realistic_rows(cfg, n: int, rng: np.random.Generator) -> list[dict]:
    """n rows with the columns of one real trial of cfg's run, numbers at random."""
    exp = Experiment(cfg)
    try:
        template = exp.trial(0)
    finally:
        exp.close()
    rows = []
    for t in range(n):
        row = {k: (float(rng.random()) if isinstance(v, float) else v) for k, v in template.items()}
        row["trial"] = t
        row["reward_eval"] = float(rng.random()) if t % 250 == 0 else math.nan
        rows.append(row)
    return rows


def trained(cfg, n: int):
    """cfg's learner after n asks and tells on a reward without physics."""
    exp = Experiment(cfg)
    exp.close()
    x = exp.codes[exp.train[0]]
    learner = exp.learner
    for _ in range(n):
        y = learner.ask(x)
        learner.tell(float(np.sin(5 * y).sum()))
    return exp, learner


def old_learner_state(learner) -> dict:
    """The learner's state as older versions pickled it (CMA-ES: its optimisers as objects)."""
    state = learner.state_dict()
    if learner.name != "cma_es":
        return state
    keep = {k: state[k] for k in ("name", "n_outputs", "n_inputs", "trials", "trial", "cma_version")}
    keep["optimisers"] = pickle.dumps({"codes": learner._codes, "optimisers": learner._optimisers,
                                       "last": learner._last, "pending": learner._pending,
                                       "pending_sigma": learner._pending_sigma}, protocol=pickle.HIGHEST_PROTOCOL)
    return keep


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench(learner_name: str, n: int, repeat: int, rows: list[dict], folder: Path) -> tuple[float, float, float, float, int, int]:
    cfg = compose_config([f"learner={learner_name}", f"trials={n}"])
    since = int(cfg.checkpoint_every)
    before = pd.DataFrame(rows[:-since])  # the frame the previous checkpoint folded
    exp, learner = trained(cfg, n)
    me = identity(cfg)
    evals = {t: {"sphere_small": 0.5} for t in range(0, n, 250)}
    rng_state = exp.rng.bit_generator.state
    run = RunFolder(folder / learner_name)
    run.check_writable()
    old_path = run.path / "checkpoint.pkl"

    def old_state():
        return {"next_trial": n, "experiment": {"learner": old_learner_state(learner), "rng": rng_state},
                "rows": rows, "evals": evals, "config": me, "wall_time_s": 1.0}

    def old_write():
        atomic_write_bytes(run.path / "trials.parquet", parquet_bytes(pd.DataFrame(rows)))
        atomic_write_bytes(old_path, pickle.dumps(old_state(), protocol=pickle.HIGHEST_PROTOCOL))

    def new_write():
        trials = Trials(before)
        for row in rows[-since:]:
            trials.append(row)
        data = run.write_trials(trials.frame())
        run.save_checkpoint({"next_trial": n, "experiment": {"learner": learner.state_dict(), "rng": rng_state},
                             "evals": [[t, r] for t, r in evals.items()], "config": me, "wall_time_s": 1.0}, data)

    fresh = Experiment(cfg)
    fresh.close()

    def old_read():
        state = pickle.loads(old_path.read_bytes())
        ls = state["experiment"]["learner"]
        if learner_name == "cma_es":  # what the old load_state_dict did
            inner = pickle.loads(ls["optimisers"])
            fresh.learner._codes, fresh.learner._optimisers = list(inner["codes"]), list(inner["optimisers"])
        else:
            fresh.learner.load_state_dict(ls)

    def new_read():
        state, _ = run.load_checkpoint()
        fresh.learner.load_state_dict(state["experiment"]["learner"])

    w_old, w_new = best_of(repeat, old_write), best_of(repeat, new_write)
    r_old, r_new = best_of(repeat, old_read), best_of(repeat, new_read)
    return w_old, w_new, r_old, r_new, old_path.stat().st_size, run.checkpoint_path.stat().st_size


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    n = args.trials
    rows = realistic_rows(compose_config(["task.steps=30"]), n, np.random.default_rng(0))
    print(f"checkpoint of a {n}-trial run ({len(rows[0])} columns), best of {args.repeat}:")
    print(f"  {'learner':13s} {'write pickle':>12s} {'write npz':>10s} {'ratio':>6s}   "
          f"{'read pickle':>11s} {'read npz':>9s} {'ratio':>6s}   {'size pkl/npz':>14s}")
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("actor_critic", "cma_es"):
            w_old, w_new, r_old, r_new, s_old, s_new = bench(name, n, args.repeat, rows, Path(tmp))
            print(f"  {name:13s} {w_old * 1e3:9.1f} ms {w_new * 1e3:7.1f} ms {w_new / w_old:5.2f}x   "
                  f"{r_old * 1e3:8.1f} ms {r_new * 1e3:6.1f} ms {r_new / r_old:5.2f}x   "
                  f"{s_old / 1e6:5.2f}/{s_new / 1e6:.2f} MB")
    print("  (write: trials.parquet + the checkpoint, to disk, fsync'd; read: the checkpoint to a loaded learner)")


if __name__ == "__main__":
    main()
