"""Runs whose damped hinge the physics could not carry: invalid, and left out of the claims.

PyBullet applies ``object.hinge_damping`` as an explicit torque −c·ω from the start of each physics
step, ω_{n+1} = (1 − x) ω_n with x = dt·c/I: past x = 1 each step reverses the spin, past 2 it grows
until Bullet's speed clamp (docs/physics.md, "The objects"). Today a run refuses such a damping before
its first trial (``cpg_lab.model.objects.validate_hinge``: x above ``MAX_DAMPING_STEP``); runs made before
that refusal existed were not refused. Each damped run is judged here by that same check on its own
config — the object's inertia about the hinge from its size and mass or density, the hand's physics
step (``physics_step``: controller.control_dt / physics.pybullet.substeps) — and is invalid where the check would
refuse it today; the reason is the refusal's own line. MuJoCo takes the damping implicitly (no step
limit), so its runs are never invalid on this count.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from cpg_lab.config.errors import ConfigError
from cpg_lab.model.objects import damped_speed, damping_step, object_mass_and_inertia, physics_step, validate_hinge

from .across_objects import is_curriculum
from .keys import SPLIT_KEYS
from .loading import Runs

EXPLICIT_DAMPER = "pybullet"   # the engine whose hinge damping is an explicit torque
KEYS = ["run", "hand", "object", "cpg", "seed", *SPLIT_KEYS]
COLUMNS = KEYS + [c for c in ("engine", "physics_dt", "inertia", "damping_step", "spin_after_step", "valid", "reason")
                  if c not in KEYS]   # the engine is a split key: once


def spin_after_step(x: float) -> str:
    """What one explicit damper step does to the hinge's spin (ω ← (1 − x) ω, damped_speed)."""
    after = damped_speed(1.0, x)
    return "grows and reverses" if after < -1 else "reverses" if after < 0 else "decays" if after < 1 else "kept"


def hinge_stability(cfg) -> dict:
    """Of one composed run config: its engine, physics step, the object's inertia about the hinge, the
    damper's step x = dt·c/I (NaN where the damper is implicit) and what it does to the spin
    (``spin_after_step``: decays, reverses, grows and reverses), and whether today's check lets it run
    (``valid``, else ``reason``: the check's one line)."""
    engine = str(OmegaConf.select(cfg, "physics.engine", default=EXPLICIT_DAMPER))
    inertia = float(object_mass_and_inertia(cfg.object)[1][2])
    if engine != EXPLICIT_DAMPER:
        return {"engine": engine, "physics_dt": np.nan, "inertia": inertia, "damping_step": np.nan,
                "spin_after_step": "", "valid": True, "reason": ""}
    dt = physics_step(cfg)
    x = damping_step(float(cfg.object.hinge_damping), inertia, dt)
    row = {"engine": engine, "physics_dt": dt, "inertia": inertia, "damping_step": x,
           "spin_after_step": spin_after_step(x), "valid": True, "reason": ""}
    try:
        validate_hinge(cfg.object, inertia, dt)
    except ConfigError as refused:
        row.update(valid=False, reason=str(refused))
    return row


def hinge_stability_table(runs: Runs) -> pd.DataFrame:
    """One row per run on a damped hinge (``hinge_damping`` > 0): its keys and ``hinge_stability``;
    empty (with the columns) when no run is damped. Runs trained across objects are not judged (their
    objects' hinges differ; the claims do not read them)."""
    r = runs.runs
    damped = r[(r["hinge_damping"].fillna(0) > 0) & ~is_curriculum(runs)]
    rows = [{**{k: info.get(k) for k in KEYS}, **hinge_stability(runs.config(info["run"]))}
            for _, info in damped.iterrows()]
    return pd.DataFrame(rows, columns=COLUMNS)


def valid_runs(runs: Runs, stability: pd.DataFrame) -> Runs:
    """``runs`` less the invalid ones of ``stability`` (``runs`` itself when none is)."""
    invalid = set(stability.loc[~stability["valid"].astype(bool), "run"]) if len(stability) else set()
    return runs if not invalid else runs.select(~runs.runs["run"].isin(invalid))


def left_out_note(stability: pd.DataFrame | None) -> str:
    """The line a claims table ends with when invalid runs were left out of it ('' when none was)."""
    bad = stability[~stability["valid"].astype(bool)] if stability is not None and len(stability) else None
    if bad is None or bad.empty:
        return ""
    cells = sorted({f"{r.hand} {r.object} at {r.hinge_damping:g}" for r in bad.itertuples()})
    return (f"Left out: {len(bad)} runs on a damped hinge the physics step cannot carry (dt·c/I above the limit "
            f"a run is refused at today; hinge_stability.csv gives each one's reason): {', '.join(cells)}.")
