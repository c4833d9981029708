"""Replaying a logged rollout: the run's simulation (built by its engine, cpg_lab/sim/engines.py) re-run
from the noise-free parameters recorded beside the rollout (cpg_lab/records.py) through the run's own
pipeline (cpg_lab/rollout.py), and the result held against the record: out and q_des bit for bit (at
the precision the record keeps), the object's angle within ANGLE_TOLERANCE at every step. Command
line: ``python -m cpg_lab.replay`` (docs/replay.md).

A rollout of a run made before parameters were recorded is re-simulated from its recorded q_des,
and says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cpg_lab import records
from cpg_lab.config.compose import config_on_object
from cpg_lab.config.errors import ConfigError
from cpg_lab.rollout import act, rollout_columns

# rad: a replay on the machine that made the run matches exactly; this allows a record's float32 copy
# (analysis/downsample.py: 6e-8 relative, ~1e-5 rad at 200 rad) and is still far below what a picture
# or the reward shows.
ANGLE_TOLERANCE = 1e-4
FROM_PARAMETERS, FROM_Q_DES = "parameters", "q_des"


class ReplayError(ValueError):
    """Input that cannot be replayed, said in one line."""


def _listing(values) -> str:
    return ", ".join(str(v) for v in values)


def pick_rollout(run: records.RunRecord, trial: int | None = None, object_name: str | None = None) -> records.Rollout:
    """The run's rollout of `trial` (its last where None) on `object_name` (needed only where it rolled
    out on several objects); ReplayError naming what was rolled out where there is none such."""
    where = run.path
    if not run.rollouts:
        raise ReplayError(f"{where}: no rollouts (no {records.ROLLOUTS}/trial_NNNNNN.parquet): "
                          "nothing to replay")
    objects = sorted({r.object for r in run.rollouts if r.object is not None})
    if object_name is not None:
        chosen = [r for r in run.rollouts if r.object == object_name]
        if not chosen:
            on = f"its objects: {_listing(objects)}" if objects else "its rollouts are on its one object: drop --object"
            raise ReplayError(f"{where}: no rollouts on {object_name!r} ({on})")
    elif objects:
        raise ReplayError(f"{where}: rolled out on {len(objects)} objects: name one with --object ({_listing(objects)})")
    else:
        chosen = run.rollouts
    if trial is None:
        return chosen[-1]
    found = [r for r in chosen if r.trial == int(trial)]
    if not found:
        raise ReplayError(f"{where}: trial {trial} was not rolled out; rolled-out trials: "
                          f"{_listing(r.trial for r in chosen)}")
    return found[0]


def simulation_config(run: records.RunRecord, rollout: records.Rollout):
    """The config of the simulation the rollout ran in (a curriculum run's: on the rollout's object)."""
    if rollout.object is None:
        return run.config
    return config_on_object(run.config, run.config.curriculum.objects[rollout.object])


@dataclass
class Replay:
    """A rollout re-simulated, beside its record (both with the rollout files' columns)."""
    run: records.RunRecord
    rollout: records.Rollout
    config: Any  # the simulation's
    record: pd.DataFrame
    replayed: pd.DataFrame
    source: str  # FROM_PARAMETERS or FROM_Q_DES
    tolerance: float = ANGLE_TOLERANCE

    @property
    def q_des_equal(self) -> bool:
        """The replay's out (where both hold it) and q_des equal to the record's, bit for bit at the
        record's own precision."""
        for quantity in ("out", "q_des"):
            cols = records.dof_columns(quantity)
            if quantity == "out" and not all(c in self.record and c in self.replayed for c in cols):
                continue
            logged = self.record[cols].to_numpy()
            if not np.array_equal(self.replayed[cols].to_numpy().astype(logged.dtype), logged):
                return False
        return True

    @property
    def angle_error(self) -> float:
        """The largest difference of the object's angle, replay against record, over the steps (rad)."""
        a = self.replayed[records.OBJECT_ANGLE].to_numpy(dtype=float)
        b = self.record[records.OBJECT_ANGLE].to_numpy(dtype=float)
        return float(np.max(np.abs(a - b)))

    @property
    def contact_steps_differing(self) -> int:
        return int(np.sum(self.replayed[records.CONTACT].to_numpy() != self.record[records.CONTACT].to_numpy()))

    @property
    def matches(self) -> bool:
        return self.q_des_equal and self.angle_error <= self.tolerance

    def note(self) -> str | None:
        if self.source == FROM_PARAMETERS:
            return None
        return (f"trial {self.rollout.trial} has no recorded parameters (made before they were recorded): "
                "re-simulated from the record's q_des")

    def verdict(self) -> str:
        """One line: what was compared and whether the replay matches."""
        what = (f"trial {self.rollout.trial}" + (f" on {self.rollout.object}" if self.rollout.object else "")
                + f" of {self.run.path}")
        if self.source == FROM_Q_DES:
            q_des = "q_des from the record"
        else:
            q_des = "q_des bit for bit" if self.q_des_equal else "q_des DIFFERS from the record"
        angle = (f"object angle within {self.angle_error:.3g} rad of the record (tolerance {self.tolerance:g} rad)"
                 if self.angle_error <= self.tolerance else
                 f"object angle off the record by up to {self.angle_error:.3g} rad (tolerance {self.tolerance:g} rad)")
        contacts = f", contact state differs on {self.contact_steps_differing} steps" if self.contact_steps_differing else ""
        return f"replay of {what}: {q_des}; {angle}{contacts}: {'matches' if self.matches else 'does NOT match'}"


def resimulate(cfg, rollout: records.Rollout, record: pd.DataFrame) -> tuple[pd.DataFrame, str]:
    """(the re-simulated rollout's columns, what it was re-simulated from)."""
    from cpg_lab.cpg.network import CPGNetwork
    from cpg_lab.sim.engines import make_simulation
    steps, dt = int(cfg.task.steps), records.control_step(cfg)
    if len(record) != steps:
        raise ReplayError(f"{rollout.path}: {len(record)} steps, but its run's task.steps is {steps}")
    try:
        sim = make_simulation(cfg)
    except ConfigError as err:  # its engine not installed here, or its config no longer builds
        raise ReplayError(f"{rollout.path}: cannot rebuild its simulation: {err}") from None
    try:
        if rollout.y is not None:
            network = CPGNetwork.from_config(cfg.cpg, records.DOF_SLOTS)
            (out, trial), source = act(network, sim, rollout.y, steps, dt), FROM_PARAMETERS
        else:
            q_des = record[records.dof_columns("q_des")].to_numpy(dtype=float)
            out, trial, source = None, sim.run_trial(q_des, sensing="full"), FROM_Q_DES
    finally:
        sim.close()
    return pd.DataFrame(rollout_columns(out, trial, steps, dt)), source


def read_run_folder(run_dir) -> records.RunRecord:
    """records.read_run, its complaints as one ReplayError line naming the folder."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReplayError(f"{run_dir}: no such folder")
    if not (run_dir / records.HYDRA / "config.yaml").is_file():
        raise ReplayError(f"{run_dir}: not a run folder (no {records.HYDRA}/config.yaml)")
    try:
        return records.read_run(run_dir)
    except ValueError as err:
        raise ReplayError(f"{run_dir}: not a readable run folder ({err})") from None


def replay(run_dir, trial: int | None = None, object_name: str | None = None,
           tolerance: float = ANGLE_TOLERANCE) -> Replay:
    """Re-simulates a run's rollout (its last where `trial` is None) and holds it against the record."""
    run = read_run_folder(run_dir)
    rollout = pick_rollout(run, trial, object_name)
    cfg = simulation_config(run, rollout)
    record = rollout.frame()
    replayed, source = resimulate(cfg, rollout, record)
    return Replay(run, rollout, cfg, record, replayed, source, tolerance)
