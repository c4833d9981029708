"""One run: N trials of propose → integrate → simulate → learn, with outputs that resume exactly."""
from __future__ import annotations

import json
import logging
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from cpg_lab import records
from cpg_lab.app.code_version import code_version
from cpg_lab.app.loggers import Loggers, check_loggers, open_loggers
from cpg_lab.app.lock import RunLock
from cpg_lab.app.outputs import RunFolder, atomic_write_bytes
from cpg_lab.app.stops import RunStopped, StopSignals, signal_name
from cpg_lab.app.trials import Trials
from cpg_lab.config.compose import config_on_object
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import check_keys, typed_learner
from cpg_lab.cpg.network import CPGNetwork
from cpg_lab.learners.base import build_learner
from cpg_lab.learners.input_code import input_code
from cpg_lab.records import DOF_SLOTS
from cpg_lab.rollout import act, rollout_columns
from cpg_lab.sim.engine import closed_on_failure
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.model.objects import validate_object
from cpg_lab.sim.engines import make_simulation

log = logging.getLogger("cpg_lab")

# Keys that change how a run is shown, not what it computes: a checkpoint made under other values resumes.
PRESENTATION_KEYS = ("overwrite", "progress", "log_every", "paths", "logger")


def identity(cfg: DictConfig) -> str:
    """The config that decides a run's numbers, as YAML: a checkpoint only resumes under the same one.
    Keys set to null are left out: null is "the engine's or the learner's own default", so a key added
    to the schema later with a null default leaves the runs made before it the same run."""
    plain = OmegaConf.to_container(cfg, resolve=True)
    for key in PRESENTATION_KEYS:
        plain.pop(key, None)
    plain.pop("hydra", None)
    if not plain.get("curriculum", {}).get("objects"):
        plain.pop("curriculum", None)  # one object: the curriculum decides nothing
    return _canonical(plain)


# An engine's per-hand tables: a run reads its own hand's entry, and only that entry decides its numbers.
PER_HAND = (("physics", "pybullet", "substeps"), ("physics", "mujoco", "timestep"))


def _own_hand(plain: dict) -> dict:
    hand = (plain.get("hand") or {}).get("name") if isinstance(plain.get("hand"), dict) else None
    for path in PER_HAND:
        node = plain
        for part in path[:-1]:
            node = node.get(part) if isinstance(node, dict) else None
        table = node.get(path[-1]) if isinstance(node, dict) else None
        if isinstance(table, dict) and hand in table:
            node[path[-1]] = {hand: table[hand]}
    return plain


def _canonical(plain: dict) -> str:
    return OmegaConf.to_yaml(OmegaConf.create(_without_nulls(_own_hand(plain))), sort_keys=True)


def _without_nulls(node):
    if isinstance(node, dict):
        return {k: _without_nulls(v) for k, v in node.items() if v is not None}
    return node


def same_identity(saved: str, me: str) -> bool:
    """Whether a kept identity (a checkpoint's, run_config/identity.yaml) is `me`, today's, once put in
    the canonical form `identity` writes (a null key is the default it names; only the run's own hand in
    a per-hand table counts)."""
    if saved == me:
        return True
    try:
        plain = OmegaConf.to_container(OmegaConf.create(saved))
    except Exception:  # noqa: BLE001 - not a config: not this one
        return False
    return isinstance(plain, dict) and _canonical(plain) == me


def validate_run(cfg: DictConfig) -> None:
    """One line naming the key for a config that cannot run: a key no schema has, a value out of range."""
    check_keys(cfg)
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


def prepare_config(cfg: DictConfig) -> DictConfig:
    """The composed config validated (validate_run), its learner node completed with its schema's
    defaults (cpg_lab/config/schema.py): the run's identity then holds every value it uses."""
    validate_run(cfg)
    cfg = cfg.copy()
    cfg.learner = typed_learner(cfg.learner)
    return cfg


class Experiment:
    """The pieces of one run, composed: a simulation and an input code per object, the CPG network,
    the learner. A run trains on one object (cfg.object) unless `curriculum.objects` names several:
    then each trial draws its object uniformly from those not held out (docs/app.md)."""

    def __init__(self, cfg: DictConfig):
        validate_run(cfg)
        self.cfg = cfg
        objects = dict(cfg.curriculum.objects) or {str(cfg.object.name): cfg.object}
        held_out = cfg.curriculum.held_out
        if held_out is not None and held_out not in objects:
            raise ConfigError(f"curriculum.held_out={held_out!r} is not in curriculum.objects "
                              f"({', '.join(objects)})")
        self.train = [name for name in objects if name != held_out]
        if not self.train:
            raise ConfigError("curriculum: every object is held out; train on at least one")
        for obj in objects.values():
            validate_object(obj)
        try:
            self.network = CPGNetwork.from_config(cfg.cpg, DOF_SLOTS)
            max_size = float(typed_learner(cfg.learner).input.max_size)
            self.codes = {name: input_code(float(o.size), str(o.shape), max_size) for name, o in objects.items()}
            self.learner = build_learner(cfg.learner, self.network.n_outputs, len(self.codes[self.train[0]]),
                                         int(cfg.trials), int(cfg.seed))
        except ValueError as err:
            raise ConfigError(str(err)) from None
        self.sims = {}
        with closed_on_failure(self):  # an object that fails to build: those built before it are closed
            for name, o in objects.items():
                self.sims[name] = make_simulation(self._with_object(o))
        self.curriculum = len(objects) > 1
        # Draws the training object per trial; never used (so no numbers change) with one object.
        self.rng = np.random.default_rng([int(cfg.seed), 0xB1EC7])
        self.steps = int(cfg.task.steps)
        self.dt = float(cfg.controller.control_dt)

    def _with_object(self, obj) -> DictConfig:
        return self.cfg if obj is self.cfg.object else config_on_object(self.cfg, obj)

    def act(self, name: str, y: np.ndarray, sensing: str = "full"):
        return act(self.network, self.sims[name], y, self.steps, self.dt, sensing)

    def trial(self, trial: int) -> dict:
        """One learning trial; returns its row of trials.parquet."""
        name = self.train[int(self.rng.integers(len(self.train)))] if len(self.train) > 1 else self.train[0]
        noise = self.learner.noise_amplitude
        y = self.learner.ask(self.codes[name])
        _, record = self.act(name, y, sensing="learning")
        reward = self.sims[name].reward(record)
        if not math.isfinite(reward):
            raise ConfigError(f"trial {trial}: the physics returned a non-finite reward ({reward})")
        info = self.learner.tell(reward)
        row = {records.TRIAL: trial, records.TRIAL_OBJECT: name, records.REWARD: reward,
               records.ROTATION: record.rotation, records.TD: info.get("td", math.nan),
               records.EVALUATION: info.get("evaluation", math.nan), records.NOISE: noise}
        row.update(self.network.decode(y))
        row.update(record.contact_fractions())
        row[records.REWARD_EVAL] = math.nan
        return row

    def rollout(self, name: str) -> tuple[float, dict, np.ndarray]:
        """A noise-free evaluation on one object: its reward, every per-step record (cpg_lab/records.py)
        and the greedy proposal y that made it."""
        y = self.learner.greedy(self.codes[name])
        out, record = self.act(name, y)
        return self.sims[name].reward(record), rollout_columns(out, record, self.steps, self.dt), y

    def evaluate(self, trial: int, row: dict, folder: RunFolder | None) -> dict[str, float]:
        """Noise-free rewards on every object into the row; with a folder, each rollout written with
        the parameters that made it (records.rollout_parameters), from which it replays bit for bit."""
        rewards = {}
        for name in self.sims:
            rewards[name], cols, y = self.rollout(name)
            if folder is not None:
                path = folder.write_rollout(trial, cols, name if self.curriculum else None)
                params = records.rollout_parameters(trial, name, y, self.network.decode(y))
                atomic_write_bytes(path.with_suffix(".json"), (json.dumps(params, indent=1) + "\n").encode())
        if self.curriculum:
            row.update({records.reward_eval_column(n): r for n, r in rewards.items()})
        row[records.REWARD_EVAL] = float(np.mean([rewards[n] for n in self.train]))
        return rewards

    def state_dict(self) -> dict:
        return {"learner": self.learner.state_dict(), "rng": self.rng.bit_generator.state}

    def load_state_dict(self, state: dict) -> None:
        self.learner.load_state_dict(state["learner"])
        self.rng.bit_generator.state = state["rng"]

    def close(self) -> None:
        for sim in self.sims.values():
            sim.close()


def _progress(cfg: DictConfig, start: int, total: int):
    mode = cfg.progress
    if mode == "auto":
        mode = "bar" if sys.stderr.isatty() else "log"
    if mode == "bar":
        from tqdm import tqdm
        return tqdm(total=total, initial=start, unit="trial", dynamic_ncols=True), mode
    return None, mode


def run_experiment(cfg: DictConfig, run_dir: Path) -> dict:
    """Run (or resume, or skip if finished) the run whose folder is run_dir. Returns result.json's dict.

    The folder is owned (run.lock) from before the finished check to every exit; SIGTERM and SIGINT
    end the run after its current trial with a checkpoint (RunStopped); docs/app.md says what each
    stop leaves behind."""
    cfg = prepare_config(cfg)
    check_loggers(cfg)  # a logger that cannot work is one line before the folder is touched
    folder = RunFolder(run_dir)
    folder.check_writable()
    lock = RunLock(folder.path)
    taken_over = lock.acquire()
    try:
        if taken_over:
            log.warning(taken_over)
        return _run_owned(cfg, folder)
    finally:
        lock.release()


def _evals_to_plain(evals: dict[int, dict[str, float]]) -> list:
    return [[trial, rewards] for trial, rewards in evals.items()]


def _evals_from_plain(pairs: list) -> dict[int, dict[str, float]]:
    return {int(trial): rewards for trial, rewards in pairs}


def _run_owned(cfg: DictConfig, folder: RunFolder) -> dict:
    run_dir = folder.path
    me = identity(cfg)
    if folder.finished and not cfg.overwrite:
        result = folder.read_result()  # a corrupt one: one line, before anything is said or put back
        kept = folder.restore_first_config()
        if kept is not None and not same_identity(kept, me):
            log.warning("%s was finished under another config than this command composes now (a default "
                        "changed?): skipped, and its .hydra/ put back as it was run; overwrite=true re-runs "
                        "it under today's config", run_dir)
        else:
            log.info("%s is finished (result.json): skipped; overwrite=true re-runs it", run_dir)
        return result
    exp = Experiment(cfg)  # every check of the config, before anything is written into the folder
    try:
        checkpoint = None if cfg.overwrite else folder.load_checkpoint()  # a bad checkpoint is one line
        if checkpoint is not None and not same_identity(checkpoint[0]["config"], me):
            raise ConfigError(f"checkpoint in {run_dir} was made with another config: delete it, or run "
                              "with overwrite=true, to start this one afresh")
        start = int(checkpoint[0]["next_trial"]) if checkpoint is not None else 0
        # Opened (a tracking server reached) before the folder changes: one that fails loses nothing.
        loggers = open_loggers(cfg, run_dir, start, checkpoint[1] if checkpoint is not None else None)
        try:
            if cfg.overwrite:
                folder.clear()
            folder.keep_first_config(me)
            result = _trials(cfg, folder, exp, me, checkpoint, loggers)
        except BaseException as err:
            loggers.close("stopped" if isinstance(err, RunStopped) else "failed")
            raise
        loggers.finish(result)
        return result
    finally:
        exp.close()


def _trials(cfg: DictConfig, folder: RunFolder, exp: Experiment, me: str, checkpoint, loggers: Loggers) -> dict:
    run_dir = folder.path
    trials = int(cfg.trials)
    rollout_at = {t % trials for t in cfg.rollout_trials}
    done_trials = Trials()
    start = 0
    evals: dict[int, float] = {}
    state = None
    if checkpoint is not None:
        state, done_trials = checkpoint[0], Trials(checkpoint[1])
        try:
            exp.load_state_dict(state["experiment"])
        except (KeyError, TypeError, ValueError) as err:
            raise ConfigError(f"checkpoint {folder.checkpoint_path} does not fit this run ({err}): delete it "
                              "to restart this run from trial 0") from None
        start, evals = int(state["next_trial"]), _evals_from_plain(state["evals"])
        log.info("resuming %s at trial %d of %d", run_dir, start, trials)
    started_at, code = time.time(), code_version()
    bar, mode = _progress(cfg, start, trials)
    t0 = time.perf_counter()
    wall_before = float(state["wall_time_s"]) if state else 0.0

    def checkpoint_at(done: int) -> None:
        """trials.parquet, then checkpoint.npz holding the same rows (each written atomically)."""
        rows_parquet = folder.write_trials(done_trials.frame())
        folder.save_checkpoint({"next_trial": done, "experiment": exp.state_dict(),
                                "evals": _evals_to_plain(evals), "config": me,
                                "wall_time_s": wall_before + time.perf_counter() - t0}, rows_parquet)

    with StopSignals() as stop:
        for trial in range(start, trials):
            try:
                row = exp.trial(trial)
                if trial in rollout_at or trial == trials - 1 or (cfg.eval_every and (trial + 1) % cfg.eval_every == 0):
                    evals[trial] = exp.evaluate(trial, row, folder if trial in rollout_at else None)
            except PhysicsDiverged as err:   # which trial: the last checkpoint is before it (resuming repeats it)
                stopped = PhysicsDiverged(f"trial {trial}: {err}")
                folder.write_failure(str(stopped))
                raise stopped from err
            done_trials.append(row)
            loggers.log(trial, row)
            done = trial + 1
            recent = float(np.mean(done_trials.recent_rewards(50)))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(reward=f"{recent:.2f}")
            elif mode == "log" and (done % cfg.log_every == 0 or done == trials):
                rate = (time.perf_counter() - t0) / (done - start)
                log.info("trial %d/%d  recent reward %.3f  ETA %.0f s", done, trials, recent, rate * (trials - done))
            written = done % cfg.checkpoint_every == 0 or done == trials
            if written:
                checkpoint_at(done)
                loggers.checkpointed()
            if stop.requested is not None and done < trials:
                if not written:
                    checkpoint_at(done)
                if bar is not None:
                    bar.close()
                message = (f"stopped by {signal_name(stop.requested)} after trial {done} of {trials}: checkpoint "
                           f"{folder.checkpoint_path}; the same command resumes this run at trial {done}")
                log.warning(message)
                stop.hand_over()  # a scheduler's own handler (submitit: requeue the job) takes it from here
                raise RunStopped(message, stop.requested)
    if bar is not None:
        bar.close()
    n_final = records.final_trials(trials, cfg.final_fraction)
    result = records.RunResult(
        final_reward=records.final_reward(done_trials.frame()[records.REWARD].to_numpy(), cfg.final_fraction),
        final_reward_eval=done_trials.last(records.REWARD_EVAL),
        final_reward_eval_by_object=evals[trials - 1],
        trained_on=exp.train, held_out=cfg.curriculum.held_out,
        final_trials=n_final, trials=trials,
        hand=cfg.hand.name, object=cfg.object.name, cpg=cfg.cpg.name, learner=cfg.learner.name,
        seed=int(cfg.seed),
        wall_time_s=wall_before + time.perf_counter() - t0,
        pid=os.getpid(), started_at=started_at, finished_at=time.time(),
        code=code,  # the code that ran this process's trials (cpg_lab/app/code_version.py)
    ).as_dict()
    folder.write_result(result)
    log.info("finished %s: final reward %.3f (mean of the last %d trials), noise-free %.3f",
             run_dir, result["final_reward"], n_final, result["final_reward_eval"])
    return result
