"""Convert a checkpoint of the old pickle format (checkpoint.pkl) into checkpoint.npz (docs/app.md).

    python scripts/convert_checkpoint.py RUN_FOLDER_OR_CHECKPOINT_PKL...

Reading a pickle runs whatever code its maker put in it: run this only on checkpoints whose maker you
trust. The run itself never reads one. Each conversion is checked by loading the new state into the
learner the run's config builds (for CMA-ES: its history is replayed from the seed and must give the
pickled optimiser's mean and step size bit for bit); the pickle is left in place, to delete once the
run has resumed. Exit code 2, with one line per failure, if any conversion failed.
"""
from __future__ import annotations

import argparse
import pickle
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab import records  # noqa: E402
from cpg_lab.app.outputs import CHECKPOINT, LEGACY_CHECKPOINT, RunFolder, parquet_bytes, to_plain  # noqa: E402
from cpg_lab.cpg.network import CPGNetwork  # noqa: E402
from cpg_lab.learners.base import build_learner  # noqa: E402
from cpg_lab.model.hand import DOF_SLOTS  # noqa: E402

CURRICULUM_RNG_KEY = 0xB1EC7  # the object-draw generator's second seed word (cpg_lab/app/experiment.py)


class NotConverted(Exception):
    pass


def cma_history(inner: dict, trials: pd.DataFrame) -> list[list[float]]:
    """−reward of every trial, per optimiser: optimiser k is the k-th object to appear in the trials
    (CMAES keeps one optimiser per input code, in order of first ask)."""
    objects = [str(o) for o in trials[records.TRIAL_OBJECT]]
    order = list(dict.fromkeys(objects))
    if len(order) != len(inner["codes"]):
        raise NotConverted(f"{len(order)} objects in the trials but {len(inner['codes'])} CMA-ES optimisers "
                           "(objects sharing an input code): cannot tell whose rewards are whose")
    fitness: list[list[float]] = [[] for _ in order]
    for obj, reward in zip(objects, trials[records.REWARD]):
        fitness[order.index(obj)].append(-float(reward))
    return fitness


def convert_cma(state: dict, trials: pd.DataFrame, seed: int) -> dict:
    """The old state (one pickle of every optimiser) as today's plain state (the history to replay)."""
    inner = pickle.loads(state["optimisers"])
    optimisers = []
    for k, (opt, fitness) in enumerate(zip(inner["optimisers"], cma_history(inner, trials))):
        done = int(opt.es.countiter) * opt.popsize
        if len(fitness) != done + len(opt.fitness) or fitness[done:] != list(opt.fitness):
            raise NotConverted(f"CMA-ES optimiser {k}: the trials' rewards do not match its told populations")
        optimisers.append({"told": np.array(fitness[:done], dtype=float).reshape(-1, opt.popsize),
                           "served": opt.population is not None,
                           "serving": np.array(opt.fitness, dtype=float),
                           "mean": np.array(opt.es.mean, dtype=float), "sigma": float(opt.es.sigma),
                           "countiter": int(opt.es.countiter)})
    plain = {k: v for k, v in state.items() if k != "optimisers"}
    plain.update(seed=int(seed), codes=[np.frombuffer(c, dtype=float).copy() for c in inner["codes"]], optimisers=optimisers,
                 last=inner["last"], pending=inner["pending"], pending_sigma=float(inner["pending_sigma"]))
    return plain


def convert(old: dict) -> tuple[dict, bytes]:
    """(state, rows' parquet bytes) of today's checkpoint from an old pickled one, checked."""
    if not isinstance(old, dict) or not {"next_trial", "rows", "config"} <= set(old):
        raise NotConverted("not a cpg_lab checkpoint (keys next_trial, rows, config missing)")
    cfg = OmegaConf.create(old["config"])
    experiment = old.get("experiment") or {  # before curricula: the object draw had not started
        "learner": old["learner"], "rng": np.random.default_rng([int(cfg.seed), CURRICULUM_RNG_KEY]).bit_generator.state}
    learner_state = experiment["learner"]
    network = CPGNetwork.from_config(cfg.cpg, DOF_SLOTS)
    learner = build_learner(cfg.learner, network.n_outputs, int(learner_state["n_inputs"]), int(cfg.trials),
                            int(cfg.seed))
    trials = records.upgraded_trials(pd.DataFrame(old["rows"]))
    if learner_state.get("name") == "cma_es" and isinstance(learner_state.get("optimisers"), bytes):
        learner_state = convert_cma(learner_state, trials, learner.seed)
    try:
        learner.load_state_dict(learner_state)
    except (KeyError, TypeError, ValueError) as err:
        raise NotConverted(f"the converted learner state does not load ({err})") from None
    state = {"next_trial": int(old["next_trial"]), "experiment": {"learner": learner_state, "rng": experiment["rng"]},
             "evals": [[int(t), r] for t, r in old.get("evals", {}).items()], "config": old["config"],
             "wall_time_s": float(old.get("wall_time_s", 0.0))}
    to_plain(state)  # plain data all through (raises TypeError otherwise)
    return state, parquet_bytes(trials)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", type=Path, help=f"run folders or their {LEGACY_CHECKPOINT}")
    failed = 0
    for path in ap.parse_args(argv).paths:
        pkl = path / LEGACY_CHECKPOINT if path.is_dir() else path
        folder = RunFolder(pkl.parent)
        try:
            if not pkl.is_file():
                raise NotConverted("no such file")
            if folder.checkpoint_path.exists():
                raise NotConverted(f"{CHECKPOINT} exists already beside it: delete one of the two")
            try:
                old = pickle.loads(pkl.read_bytes())  # the user chose to trust this file
            except Exception as err:
                raise NotConverted(f"not a readable pickle ({type(err).__name__})") from None
            state, rows = convert(old)
            folder.save_checkpoint(state, rows)
            print(f"converted {pkl} -> {folder.checkpoint_path} (resumes at trial {state['next_trial']}); "
                  f"delete {pkl.name} once the run has resumed")
        except (NotConverted, OSError) as err:
            print(f"error: {pkl}: {err}", file=sys.stderr)
            failed = 1
    return 2 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
