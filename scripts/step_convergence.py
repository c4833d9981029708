"""python scripts/step_convergence.py RUN... [--csv FILE]: is a learned motion's rotation the physics' or the
physics step's? Each MuJoCo run's last rollout (a CPG run's, or a PPO run's from `python -m
cpg_lab.baselines.ppo --rollout`) is run again as one trial from its q_des at the engine's step, at half
and at a quarter of it, and on PyBullet; the rotation at each, with the index command's rhythm
(analysis.measures.rhythm). A motion is resolved by the step where the quarter step changes its rotation
by at most RESOLVED of it (docs/baselines.md, "Is the motion the physics'?", set before PPO's runs were
read). A PPO run's policy acts on what it observes, so its commands replayed at another step are no longer
its own: it is also run closed loop at each step (and on PyBullet), the same bar applied. Prints a
Markdown table (and the closed-loop one where there are PPO runs); --csv also writes its rows."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis.markdown import table as markdown_table  # noqa: E402
from analysis.measures import rhythm  # noqa: E402
from cpg_lab import records  # noqa: E402
from cpg_lab.config.errors import ConfigError  # noqa: E402
from cpg_lab.envs.cpg_rotate import composed  # noqa: E402  (run.py's composition and checks)
from cpg_lab.sim.engines import make_simulation  # noqa: E402

RESOLVED = 0.10        # the largest change of |rotation| at a quarter of the step, as a share of it
FRACTIONS = (1.0, 0.5, 0.25)


def run_overrides(run: Path) -> list[str]:
    """The overrides that made the run: a PPO run's from its result.json, a CPG run's from the Hydra
    overrides of its first launch (launcher and output paths left out: they decide no number)."""
    result = records.read_result(run)
    if result is not None and result.get("learner") == "ppo":
        return list(result["overrides"])
    path = records.first_launch_file(run, "overrides.yaml")
    if path.is_file():
        saved = yaml.safe_load(path.read_text()) or []
        return [o for o in saved if not o.lstrip("+~").startswith(("hydra", "paths."))]
    raise ConfigError(f"{run}: neither a PPO run's result.json nor a run's overrides.yaml")


def trial_rotation(overrides: list[str], q_des: np.ndarray) -> float:
    sim = make_simulation(composed(overrides))
    try:
        return float(sim.run_trial(q_des, sensing="full").rotation)
    finally:
        sim.close()


def converge(run: Path) -> dict:
    """One run: its index rhythm, then the rotation of its last rollout's q_des at each step fraction of
    MuJoCo's and on PyBullet (the run's own overrides otherwise)."""
    overrides = run_overrides(run)
    rollouts = records.rollouts_of(run)
    if not rollouts:
        raise ConfigError(f"{run}: no rollout (for a PPO run: python -m cpg_lab.baselines.ppo --rollout {run})")
    frame = rollouts[-1].frame()
    cfg = composed(overrides)
    if cfg.physics.engine != "mujoco":
        raise ConfigError(f"{run}: a {cfg.physics.engine} run; this check halves MuJoCo's step (physics=mujoco)")
    hand = cfg.hand.name
    step = float(cfg.physics.mujoco.timestep[hand])
    q_des = frame[records.dof_columns("q_des")].to_numpy()
    t = frame[records.TIME].to_numpy()
    _centre, amplitude, hz = rhythm(frame[records.dof_column("q_des", "FE_I")].to_numpy(), t)
    row = {"run": str(run), "hand": hand, "object": cfg.object.name, "index_hz": hz,
           "index_amplitude_rad": amplitude, "recorded": float(frame[records.OBJECT_ANGLE].iloc[-1])}
    # each variant's overrides, keyed by its column's suffix: MuJoCo at each step fraction, then PyBullet
    variants = {f"{f:g}": [*overrides, f"physics.mujoco.timestep.{hand}={step * f!r}"] for f in FRACTIONS}
    variants["pybullet"] = [o for o in overrides if o != "physics=mujoco"] + ["physics=pybullet"]
    for name, variant in variants.items():
        row["pybullet" if name == "pybullet" else f"step_{name}"] = trial_rotation(variant, q_des)
    row["change_at_quarter"], row["resolved"] = change_at_quarter(row, "step")
    if records.read_result(run).get("learner") == "ppo":
        from cpg_lab.baselines.ppo import closed_loop_rotation
        for name, variant in variants.items():
            row[f"closed_loop_{name}"] = closed_loop_rotation(run, variant)
        row["closed_loop_change_at_quarter"], row["closed_loop_resolved"] = change_at_quarter(row, "closed_loop")
    return row


def change_at_quarter(row: dict, prefix: str) -> tuple[float, bool]:
    """The change of |rotation| from the run's step to a quarter of it, as a share; within RESOLVED?"""
    first, last = abs(row[f"{prefix}_{FRACTIONS[0]:g}"]), abs(row[f"{prefix}_{FRACTIONS[-1]:g}"])
    change = (last - first) / first if first > 0 else float("nan")
    return change, bool(abs(change) <= RESOLVED)


def to_markdown(rows: pd.DataFrame) -> str:
    head = ["run", "index rhythm (Hz)", *(f"rotation at step × {f:g} (rad)" for f in FRACTIONS),
            "change at × 0.25", "PyBullet (rad)", "resolved"]
    body = [["/".join(Path(r["run"]).parts[-2:]), f"{r['index_hz']:.1f}",
             *(f"{r[f'step_{f:g}']:+.2f}" for f in FRACTIONS), f"{r['change_at_quarter']:+.1%}",
             f"{r['pybullet']:+.2f}", "yes" if r["resolved"] else "no"] for r in rows.to_dict("records")]
    lines = markdown_table(head, body)
    if "closed_loop_resolved" in rows:
        policies = rows[rows["closed_loop_resolved"].notna()]
        head = ["run (the policy acting, closed loop)", *(f"rotation at step × {f:g} (rad)" for f in FRACTIONS),
                "change at × 0.25", "PyBullet (rad)", "resolved"]
        body = [["/".join(Path(r["run"]).parts[-2:]), *(f"{r[f'closed_loop_{f:g}']:+.2f}" for f in FRACTIONS),
                 f"{r['closed_loop_change_at_quarter']:+.1%}", f"{r['closed_loop_pybullet']:+.2f}",
                 "yes" if r["closed_loop_resolved"] else "no"] for r in policies.to_dict("records")]
        lines += ["", *markdown_table(head, body)]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python scripts/step_convergence.py", description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path)
    p.add_argument("--csv", type=Path)
    a = p.parse_args(argv)
    try:
        rows = pd.DataFrame([converge(run) for run in a.runs])
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if a.csv:
        rows.to_csv(a.csv, index=False, float_format="%.6g")
    print(to_markdown(rows), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
