"""One trial from the learner's y, written once for the run, the replay and the environments:
y → the CPG's trajectory out (Eqs 3, 9–12) → q_des (the hand's ranges) → the simulated record →
the rollout file's columns (cpg_lab/records.py)."""
from __future__ import annotations

import numpy as np

from cpg_lab import records


def act(network, sim, y, steps: int, dt: float, sensing: str = "full"):
    """The trial `y` makes in `sim` (cpg_lab/sim/simulation.py). -> (out, record)."""
    out = network.trajectory(np.asarray(y, dtype=float), steps=steps, dt=dt)
    return out, sim.run_trial(sim.hand.out_to_q_des(out), sensing=sensing)


def rollout_columns(out: np.ndarray | None, record, steps: int, dt: float) -> dict[str, np.ndarray]:
    """A rollout file's columns: STEP, TIME, each slot's `out` (where known), then the record's."""
    cols = {records.STEP: np.arange(steps), records.TIME: np.arange(1, steps + 1) * dt}
    if out is not None:
        cols.update({records.dof_column("out", s): out[:, i] for i, s in enumerate(records.DOF_SLOTS)})
    cols.update(record.columns())
    return cols
