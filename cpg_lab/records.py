"""What a run writes and what reads it back: the one contract between cpg_lab's run and the analysis.

A run folder (docs/architecture.md, "Outputs") holds

- ``trials.parquet``: a row per trial (TRIAL_COLUMNS, the CPG's decoded parameters, the contact
  fractions ``contact.<state>``, and ``reward_eval`` — with several objects ``reward_eval.<object>``
  too — where a noise-free evaluation was made);
- ``rollouts/[<object>/]trial_NNNNNN.parquet``: a row per control step of a noise-free rollout
  (STEP, TIME, ``out.<slot>``, ``q_des.<slot>``, ``q.<slot>``, ``torque.<slot>``, fingertips,
  CONTACT, forces, OBJECT_ANGLE), and beside it ``trial_NNNNNN.json``: the noise-free parameters
  that made it (the learner's greedy outputs y and the CPG's decoding of them), from which the run's
  pipeline (cpg_lab/rollout.py) gives the rollout's ``out`` and ``q_des`` bit for bit;
- ``result.json`` (a RunResult: RESULT_KEYS, with SCHEMA_VERSION), written last: the mark of a finished run;
- ``run_config/`` and ``.hydra/``: the config it was made with.

``read_run`` returns all of it, the config on today's schema (keys a run lacks take their defaults).
"""
from __future__ import annotations

import copy
import functools
import json
import math
import os
import re
import tempfile
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pandas as pd

from cpg_lab.config.schema import LEARNER_SCHEMAS, ControllerConfig, RunConfig, with_defaults

__all__ = ["SCHEMA_VERSION", "DOF_SLOTS", "CONTACT_STATES", "CONTROL_DT", "FINAL_FRACTION",
           "final_trials", "final_reward", "read_run", "RunRecord", "Rollout", "contact_fractions", "coast_share"]

# 1: result.json without a version, rollouts without their parameters; 2: with them; 3: the per-trial
# object is TRIAL_OBJECT (it was `object`, the name of the run's own key). The committed runs of 1 and 2
# were rewritten on today's names and config keys once (scripts/migrate_runs.py); the version still says
# whether a run's rollouts carry their parameters.
SCHEMA_VERSION = 3

# ---------------------------------------------------------------------- a run folder's files
TRIALS, ROLLOUTS, RESULT = "trials.parquet", "rollouts", "result.json"
HYDRA = ".hydra"  # Hydra's hydra.output_subdir: config.yaml, overrides.yaml of the last launch
FIRST_HYDRA = "run_config"  # the .hydra/ files of a run's first start: Hydra rewrites .hydra/ at every launch
LAUNCH_FILES = ("config.yaml", "overrides.yaml")  # what Hydra writes to .hydra/ and run_config/ keeps of the first


def first_launch_file(run_dir: Path, name: str) -> Path:
    """The run's first launch's ``name`` (one of LAUNCH_FILES): run_config/'s, or .hydra/'s where
    run_config/ has none — a committed copy keeps one where the two are the same (analysis/downsample.py)."""
    first = Path(run_dir) / FIRST_HYDRA / name
    return first if first.is_file() else Path(run_dir) / HYDRA / name

# ---------------------------------------------------------------------- the hand and its contacts
DOF_SLOTS = ("FE_I", "AA_I", "FE_T", "ROT_T")  # every hand's four controlled DOFs, in this order (docs/architecture.md)
CONTACT_STATES = ("none", "index", "thumb", "both")  # a rollout's CONTACT: 0, 1, 2, 3 (index + 2·thumb)
FINGERS = ("index", "thumb")
CONTROL_DT = ControllerConfig.control_dt  # s: one step of the CPG trajectory (controller.control_dt's default)
FINAL_FRACTION = RunConfig.final_fraction  # the default of a run's `final_fraction`

# ---------------------------------------------------------------------- trials.parquet
TRIAL, TRIAL_OBJECT, REWARD, ROTATION = "trial", "trial_object", "reward", "rotation"
TD, EVALUATION, NOISE, REWARD_EVAL = "td", "evaluation", "noise", "reward_eval"
TRIAL_COLUMNS = (TRIAL, TRIAL_OBJECT, REWARD, ROTATION, TD, EVALUATION, NOISE)
ROWS_COLUMN = "trials_in_row"  # downsampled trials (analysis/downsample.py): trials each row stands for

# ---------------------------------------------------------------------- rollouts/*.parquet
STEP, TIME, CONTACT, OBJECT_ANGLE = "step", "t", "contact", "object_angle"
DOF_QUANTITIES = ("out", "q_des", "q", "torque")  # per DOF slot: CPG output, desired and actual angle, torque


def contact_column(state: str) -> str:
    """trials.parquet: the fraction of a trial's steps in a contact state."""
    return f"contact.{state}"


def reward_eval_column(object_name: str) -> str:
    """trials.parquet: the noise-free reward on one object (runs on several objects)."""
    return f"{REWARD_EVAL}.{object_name}"


def dof_column(quantity: str, slot: str) -> str:
    """A rollout's column of one DOF slot: 'q_des.FE_I'."""
    return f"{quantity}.{slot}"


def dof_columns(quantity: str, slots: Sequence[str] = DOF_SLOTS) -> list[str]:
    return [dof_column(quantity, s) for s in slots]


def tip_column(finger: str, axis: str) -> str:
    """A rollout's fingertip coordinate (m, relative to the object's centre): 'tip.index.x'."""
    return f"tip.{finger}.{axis}"


def force_column(finger: str) -> str:
    """A rollout's summed normal force of one finger on the object (N)."""
    return f"force.{finger}"


# ---------------------------------------------------------------------- read beside the columns
IDENTITY = "identity.yaml"  # in FIRST_HYDRA: the resolved config that decides a run's numbers (cpg_lab/app/outputs.py)


def gate_column(expert: str) -> str:
    """trials.parquet: CPG-H's selector gate s_j of one expert CPG (Eq. 5): 'gate.C'."""
    return f"gate.{expert}"


def contact_fractions(contact) -> np.ndarray:
    """The fraction of steps in each of CONTACT_STATES, from a rollout's CONTACT codes (clipped to them)."""
    c = np.asarray(contact, dtype=int).clip(0, len(CONTACT_STATES) - 1)
    return np.bincount(c, minlength=len(CONTACT_STATES)) / max(len(c), 1)


def coast_share(object_angle, contact) -> float:
    """The share of the object's travel (the sum of |Δ OBJECT_ANGLE| over control steps, from the start
    state's angle 0) made in steps that end with no finger touching it (CONTACT 0): ~1 for one flick and
    a long coast, ~0 for an object turned only while pushed; 0 for an object that never moves."""
    travel = np.abs(np.diff(np.asarray(object_angle, dtype=float), prepend=0.0))
    total = travel.sum()
    return float(travel[np.asarray(contact) == 0].sum() / total) if total > 0 else 0.0


def control_step(cfg: Any) -> float:
    """The run's control step (s): controller.control_dt, its default where a config lacks it."""
    try:
        value = cfg.controller.control_dt if cfg is not None else None
    except (AttributeError, KeyError):
        value = None
    return CONTROL_DT if value is None else float(value)


# ---------------------------------------------------------------------- the final reward
def final_trials(trials: int | float, fraction: float = FINAL_FRACTION) -> int:
    """How many of the last trials "the reward at the end of learning" averages: the fraction of
    them rounded up (computed to 1e-9, so 5% of 5000 is 250, not 251), at least one."""
    return max(1, math.ceil(round(fraction * trials, 9)))


def final_reward(rewards: np.ndarray, fraction: float = FINAL_FRACTION, trials_in_row=None) -> float:
    """Mean reward over the last ``final_trials`` of a run's trials (the run's ``final_fraction``).

    ``trials_in_row``: for downsampled trials (analysis/downsample.py), how many trials each row's
    mean stands for; the last rows are weighted by it, the oldest of them cut to make up exactly
    ``final_trials(their sum)`` trials."""
    rewards = np.asarray(rewards, dtype=float)
    if len(rewards) == 0:
        return float("nan")
    if trials_in_row is None:
        return float(np.mean(rewards[-final_trials(len(rewards), fraction):]))
    w = np.asarray(trials_in_row, dtype=float)[::-1]
    k = final_trials(w.sum(), fraction)
    taken = np.clip(k - (np.cumsum(w) - w), 0.0, w)  # trials taken from each row, newest first
    return float(np.dot(rewards[::-1], taken) / taken.sum())


# ---------------------------------------------------------------------- result.json
@dataclass
class RunResult:
    """result.json, written last: the mark of a finished run. Its keys are these fields, written once."""
    final_reward: float             # the mean reward over the last final_trials trials
    final_reward_eval: float        # the noise-free reward at the last trial (mean over trained objects)
    final_reward_eval_by_object: dict
    trained_on: list
    held_out: str | None
    final_trials: int
    trials: int
    hand: str
    object: str
    cpg: str
    learner: str
    seed: int
    wall_time_s: float
    # Where and when the process that finished it ran, and its code (not part of the science).
    pid: int
    started_at: float
    finished_at: float
    code: Any
    schema_version: int = SCHEMA_VERSION

    def as_dict(self) -> dict:
        """The JSON object, schema_version first."""
        plain = {f.name: copy.deepcopy(getattr(self, f.name)) for f in fields(self)}
        return {"schema_version": plain.pop("schema_version"), **plain}


RESULT_KEYS = ("schema_version", *(f.name for f in fields(RunResult) if f.name != "schema_version"))


def result_version(result: dict) -> int:
    """The schema version of a result.json (1 for those written before it carried one)."""
    return int(result.get("schema_version", 1))


# ---------------------------------------------------------------------- writing
def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename: readers never see half a file (every
    file of a run folder, and its small copies, is written so)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise



# ---------------------------------------------------------------------- a rollout's parameters
def rollout_parameters(trial: int, object_name: str, y: np.ndarray, decoded: dict[str, float]) -> dict:
    """The JSON beside a rollout: the noise-free outputs y (floats round-trip exactly through JSON)
    and the CPG's decoding of them (docs/cpg_and_learner.md)."""
    return {"schema_version": SCHEMA_VERSION, "trial": int(trial), "object": str(object_name),
            "y": [float(v) for v in np.asarray(y, dtype=float)],
            "parameters": {k: float(v) for k, v in decoded.items()}}


# ---------------------------------------------------------------------- reading a run
_ROLLOUT_RE = re.compile(r"trial_(\d+)\.parquet$")


@dataclass
class Rollout:
    """One noise-free rollout of a run: its file, and (runs of SCHEMA_VERSION ≥ 2) its parameters."""
    trial: int
    object: str | None  # None: the run's one object
    path: Path
    parameters: dict | None = None  # rollout_parameters(...) as written, None for older runs

    @property
    def y(self) -> np.ndarray | None:
        return None if self.parameters is None else np.asarray(self.parameters["y"], dtype=float)

    def frame(self) -> pd.DataFrame:
        return pd.read_parquet(self.path)


def rollouts_of(run_dir: Path) -> list[Rollout]:
    """Every rollout of a run, in trial order (a run on several objects: per object, by name)."""
    base = Path(run_dir) / ROLLOUTS
    if not base.is_dir():
        return []
    found = []
    for folder, name in [(base, None)] + [(d, d.name) for d in sorted(base.iterdir()) if d.is_dir()]:
        for f in folder.iterdir():
            m = _ROLLOUT_RE.search(f.name)
            if m:
                side = f.with_suffix(".json")
                params = json.loads(side.read_text()) if side.is_file() else None
                found.append(Rollout(int(m.group(1)), name, f, params))
    return sorted(found, key=lambda r: (r.object or "", r.trial))


@functools.lru_cache(maxsize=None)
def _defaults(learner: str | None) -> dict:
    """RunConfig's defaults as plain containers (the learner's schema's too, by its name)."""
    from omegaconf import OmegaConf
    plain = OmegaConf.to_container(OmegaConf.structured(RunConfig))
    if learner in LEARNER_SCHEMAS:
        plain["learner"] = OmegaConf.to_container(OmegaConf.structured(LEARNER_SCHEMAS[learner]))
    return plain


def _merged(defaults: Any, saved: Any) -> Any:
    """`saved` over `defaults` (mappings key by key; anything else: the saved value)."""
    if isinstance(defaults, dict) and isinstance(saved, dict):
        out = {k: copy.deepcopy(v) for k, v in defaults.items()}
        for k, v in saved.items():
            out[k] = _merged(out[k], v) if k in out else v
        return out
    return saved


def read_settings(run_dir: Path) -> dict:
    """A run's config (.hydra/config.yaml) as plain containers, every key it lacks at its schema
    default, interpolations unresolved; ValueError if unreadable. (``read_config`` types it.)"""
    import yaml
    from omegaconf._utils import get_yaml_loader  # the YAML dialect OmegaConf writes and reads
    try:
        saved = yaml.load((Path(run_dir) / HYDRA / "config.yaml").read_text(), Loader=get_yaml_loader())
        if not isinstance(saved, dict):
            raise TypeError("not a mapping")
    except Exception as err:  # noqa: BLE001 - one reason, whatever broke
        raise ValueError(f"{HYDRA}/config.yaml unreadable ({type(err).__name__})") from None
    learner = saved.get("learner")
    return _merged(_defaults(learner.get("name") if isinstance(learner, dict) else None), saved)


def setting(settings: dict, key: str, default: Any = None) -> Any:
    """settings["a"]["b"] for key "a.b"; `default` where a part is missing or None."""
    node: Any = settings
    for part in key.split("."):
        if not isinstance(node, dict) or node.get(part) is None:
            return default
        node = node[part]
    return node


@dataclass
class RunRecord:
    """A run folder read through the contract."""
    path: Path
    settings: dict  # read_settings: the config as plain containers, defaults filled
    trials: pd.DataFrame
    result: dict | None  # result.json; None: unfinished
    rollouts: list[Rollout] = field(default_factory=list)

    @functools.cached_property
    def config(self) -> Any:
        """The config typed on today's schema (cpg_lab.config.schema.with_defaults)."""
        return read_config(self.path)

    @property
    def finished(self) -> bool:
        return self.result is not None

    @property
    def evaluations(self) -> pd.DataFrame:
        """The noise-free evaluations: the trials' rows with a reward_eval (and reward_eval.<object>)."""
        if REWARD_EVAL not in self.trials.columns:
            return pd.DataFrame(columns=[TRIAL, REWARD_EVAL])
        cols = [TRIAL] + [c for c in self.trials.columns if c == REWARD_EVAL or c.startswith(REWARD_EVAL + ".")]
        return self.trials.loc[self.trials[REWARD_EVAL].notna(), cols].reset_index(drop=True)

    @property
    def final_fraction(self) -> float:
        return float(setting(self.settings, "final_fraction", FINAL_FRACTION))

    def final_reward(self) -> float:
        """The mean reward over the run's own final fraction of its trials (downsampled or not)."""
        w = self.trials[ROWS_COLUMN].to_numpy() if ROWS_COLUMN in self.trials.columns else None
        return final_reward(self.trials[REWARD].to_numpy(dtype=float), self.final_fraction, w)


def read_config(run_dir: Path):
    """A run's config (.hydra/config.yaml) on today's schema; ValueError if unreadable."""
    from omegaconf import OmegaConf
    try:
        return with_defaults(OmegaConf.load(Path(run_dir) / HYDRA / "config.yaml"))
    except Exception as err:  # noqa: BLE001 - one reason, whatever broke
        raise ValueError(f"{HYDRA}/config.yaml unreadable ({type(err).__name__})") from None


def read_result(run_dir: Path) -> dict | None:
    """result.json, None where there is none (an unfinished run); ValueError naming it corrupt where it
    is there but not a JSON object (written whole or not at all, so a corrupt one was damaged since)."""
    path = Path(run_dir) / RESULT
    if not path.is_file():
        return None
    try:
        result = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise ValueError(f"{RESULT} corrupt ({type(err).__name__}: {str(err)[:80]})") from None
    if not isinstance(result, dict):
        raise ValueError(f"{RESULT} corrupt (a JSON {type(result).__name__}, not an object)")
    return result


def read_trials(run_dir: Path) -> pd.DataFrame:
    """trials.parquet in trial order; ValueError naming what is wrong."""
    import pyarrow.parquet as pq
    path = Path(run_dir) / TRIALS
    if not path.is_file():
        raise ValueError(f"{TRIALS} missing")
    try:
        trials = pq.read_table(path).to_pandas()
    except Exception as err:  # noqa: BLE001
        raise ValueError(f"{TRIALS} corrupt ({type(err).__name__}: {str(err)[:80]})") from None
    if REWARD not in trials.columns:
        raise ValueError(f"{TRIALS} has no '{REWARD}' column")
    if TRIAL not in trials.columns:
        trials.insert(0, TRIAL, np.arange(len(trials)))
    return trials.sort_values(TRIAL, kind="stable").reset_index(drop=True)


def read_run(run_dir: str | Path) -> RunRecord:
    """A run folder: its config with defaults, trials, result, rollouts with their parameters."""
    run_dir = Path(run_dir)
    return RunRecord(run_dir, read_settings(run_dir), read_trials(run_dir), read_result(run_dir),
                     rollouts_of(run_dir))
