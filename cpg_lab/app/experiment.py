"""One run: N trials of propose → integrate → simulate → learn, with outputs that resume exactly."""
from __future__ import annotations

import logging
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from cpg_lab.app.outputs import RunFolder
from cpg_lab.config.errors import ConfigError
from cpg_lab.cpg.network import CPGNetwork
from cpg_lab.learners.base import build_learner
from cpg_lab.learners.input_code import input_code
from cpg_lab.sim.hand import DOF_SLOTS
from cpg_lab.sim.objects import validate_object
from cpg_lab.sim.simulation import Simulation

log = logging.getLogger("cpg_lab")

# Keys that change how a run is shown, not what it computes: a checkpoint made under other values resumes.
PRESENTATION_KEYS = ("overwrite", "progress", "log_every", "paths")


def identity(cfg: DictConfig) -> str:
    """The config that decides a run's numbers, as YAML: a checkpoint only resumes under the same one."""
    plain = OmegaConf.to_container(cfg, resolve=True)
    for key in PRESENTATION_KEYS:
        plain.pop(key, None)
    plain.pop("hydra", None)
    return OmegaConf.to_yaml(OmegaConf.create(plain), sort_keys=True)


def validate_run(cfg: DictConfig) -> None:
    if cfg.trials < 1:
        raise ConfigError(f"trials={cfg.trials}: must be ≥ 1")
    if cfg.checkpoint_every < 1:
        raise ConfigError(f"checkpoint_every={cfg.checkpoint_every}: must be ≥ 1")
    if cfg.task.steps < 1:
        raise ConfigError(f"task.steps={cfg.task.steps}: must be ≥ 1")
    if cfg.task.direction not in (-1, 0, 1):
        raise ConfigError(f"task.direction={cfg.task.direction}: use 0 (|rotation|), 1 or -1")
    if not 0 < cfg.final_fraction <= 1:
        raise ConfigError(f"final_fraction={cfg.final_fraction}: must be in (0, 1]")
    for t in cfg.rollout_trials:
        if not -cfg.trials <= t < cfg.trials:
            raise ConfigError(f"rollout_trials has {t}: outside the {cfg.trials} trials (−1 is the last)")


class Experiment:
    """The pieces of one run, composed: simulation, CPG network, learner, the object's input code."""

    def __init__(self, cfg: DictConfig):
        validate_run(cfg)
        validate_object(cfg.object)
        self.cfg = cfg
        try:
            self.network = CPGNetwork.from_config(cfg.cpg, DOF_SLOTS)
            self.x = input_code(float(cfg.object.size), str(cfg.object.shape), float(cfg.task.max_size))
            self.learner = build_learner(cfg.learner, self.network.n_outputs, len(self.x), int(cfg.trials),
                                         int(cfg.seed))
        except ValueError as err:
            raise ConfigError(str(err)) from None
        self.sim = Simulation(cfg)
        self.steps = int(cfg.task.steps)
        self.dt = float(cfg.controller.control_dt)

    def act(self, y: np.ndarray):
        out = self.network.trajectory(y, steps=self.steps, dt=self.dt)
        record = self.sim.run_trial(self.sim.hand.out_to_q_des(out))
        return out, record

    def trial(self, trial: int) -> dict:
        """One learning trial; returns its row of trials.parquet."""
        noise = self.learner.noise_amplitude
        y = self.learner.ask(self.x)
        _, record = self.act(y)
        reward = self.sim.reward(record)
        if not math.isfinite(reward):
            raise ConfigError(f"trial {trial}: the physics returned a non-finite reward ({reward})")
        info = self.learner.tell(reward)
        row = {"trial": trial, "reward": reward, "rotation": record.rotation,
               "td": info.get("td", math.nan), "evaluation": info.get("evaluation", math.nan), "noise": noise}
        row.update(self.network.decode(y))
        row.update(record.contact_fractions())
        row["reward_eval"] = math.nan
        return row

    def rollout(self) -> tuple[float, dict]:
        """A noise-free evaluation: the greedy proposal, every per-step record."""
        y = self.learner.greedy(self.x)
        out, record = self.act(y)
        cols = {"step": np.arange(self.steps), "t": np.arange(1, self.steps + 1) * self.dt}
        cols.update({f"out.{s}": out[:, i] for i, s in enumerate(DOF_SLOTS)})
        cols.update(record.columns())
        return self.sim.reward(record), cols


def _progress(cfg: DictConfig, start: int, total: int):
    mode = cfg.progress
    if mode == "auto":
        mode = "bar" if sys.stderr.isatty() else "log"
    if mode == "bar":
        from tqdm import tqdm
        return tqdm(total=total, initial=start, unit="trial", dynamic_ncols=True), mode
    return None, mode


def run_experiment(cfg: DictConfig, run_dir: Path) -> dict:
    """Run (or resume, or skip if finished) the run whose folder is run_dir. Returns result.json's dict."""
    folder = RunFolder(run_dir)
    folder.check_writable()
    if folder.finished and not cfg.overwrite:
        log.info("%s is finished (result.json): skipped; overwrite=true re-runs it", run_dir)
        return folder.read_result()
    if cfg.overwrite:
        folder.clear()
    exp = Experiment(cfg)
    me = identity(cfg)
    trials = int(cfg.trials)
    rollout_at = {t % trials for t in cfg.rollout_trials}
    rows: list[dict] = []
    start = 0
    evals: dict[int, float] = {}
    state = folder.load_checkpoint()
    if state is not None:
        if state["config"] != me:
            raise ConfigError(f"checkpoint in {run_dir} was made with another config: delete it, or run "
                              "with overwrite=true, to start this one afresh")
        exp.learner.load_state_dict(state["learner"])
        rows, start, evals = state["rows"], state["next_trial"], state["evals"]
        log.info("resuming %s at trial %d of %d", run_dir, start, trials)
    started_at = time.time()
    bar, mode = _progress(cfg, start, trials)
    t0 = time.perf_counter()
    wall_before = state["wall_time_s"] if state else 0.0
    for trial in range(start, trials):
        rows.append(exp.trial(trial))
        if trial in rollout_at or (cfg.eval_every and (trial + 1) % cfg.eval_every == 0):
            reward_eval, cols = exp.rollout()
            rows[-1]["reward_eval"] = evals[trial] = reward_eval
            if trial in rollout_at:
                folder.write_rollout(trial, cols)
        done = trial + 1
        recent = float(np.mean([r["reward"] for r in rows[-50:]]))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(reward=f"{recent:.2f}")
        elif mode == "log" and (done % cfg.log_every == 0 or done == trials):
            rate = (time.perf_counter() - t0) / (done - start)
            log.info("trial %d/%d  recent reward %.3f  ETA %.0f s", done, trials, recent, rate * (trials - done))
        if done % cfg.checkpoint_every == 0 or done == trials:
            folder.write_trials(rows)
            folder.save_checkpoint({"next_trial": done, "learner": exp.learner.state_dict(), "rows": rows,
                                    "evals": evals, "config": me,
                                    "wall_time_s": wall_before + time.perf_counter() - t0})
    if bar is not None:
        bar.close()
    n_final = max(1, int(round(cfg.final_fraction * trials)))
    result = {
        "final_reward": float(np.mean([r["reward"] for r in rows[-n_final:]])),
        "final_reward_eval": evals.get(trials - 1, math.nan),
        "final_trials": n_final,
        "trials": trials,
        "hand": cfg.hand.name, "object": cfg.object.name, "cpg": cfg.cpg.name, "learner": cfg.learner.name,
        "seed": int(cfg.seed),
        "wall_time_s": wall_before + time.perf_counter() - t0,
        # Where and when this process ran (the launcher tests read them; not part of the science).
        "pid": os.getpid(), "started_at": started_at, "finished_at": time.time(),
    }
    folder.write_result(result)
    log.info("finished %s: final reward %.3f (mean of the last %d trials), noise-free %.3f",
             run_dir, result["final_reward"], n_final, result["final_reward_eval"])
    exp.sim.close()
    return result
