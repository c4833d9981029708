"""The reward unit's second protocol (docs/calibration.md, "The reward unit, second protocol"): the learned
final reward on the declared cells, per unit and engine, scored against the paper's scale, and the rule's choice.

    python scripts/calibrate_unit.py results/reward_unit results/reward_unit_mujoco \
        results/paper_grid_rad results/paper_grid_rad_mujoco

Reads every finished run (result.json) under the folders, keeps those of the protocol's cells, prints one
row per engine × unit (runs found of the 24, G, s) and the pooled scores, and the choice once every cell
of every unit is in on both engines. Bad input (a folder that does not exist, none of the protocol's runs
under the folders, an unknown unit): one line, exit 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import paper_values  # noqa: E402
from cpg_lab.records import RESULT, first_launch_file  # noqa: E402
from cpg_lab.model.reward import REWARD_UNITS  # noqa: E402

# The protocol's cells, as docs/calibration.md declares them.
HANDS = ("icub", "dlr")
OBJECT = "sphere_small"
CPGS = ("S", "M", "C", "H")
SEEDS = (0, 1, 2)
TRIALS = 5000
HINGE_FRICTION = 0.01
ENGINES = ("pybullet", "mujoco")
UNITS = ("rad", "turn", "rad_per_s")  # the candidates, and the order a near tie is settled in
NEAR_TIE = 0.10  # two pooled scores this close are a near tie
RUNS_PER_UNIT = len(HANDS) * len(CPGS) * len(SEEDS)


class BadInput(Exception):
    """One line for the user; exit 2."""


def paper_scale() -> float:
    """P: the geometric mean of the paper's final rewards on the protocol's hand × CPG cells."""
    paper = paper_values.final_rewards()
    shape, size = OBJECT.split("_")
    cells = paper[(paper["shape"] == shape) & (paper["size"] == size) & paper["hand"].isin(HANDS)
                  & paper["cpg"].isin(CPGS)]
    assert len(cells) == len(HANDS) * len(CPGS), "the paper's tables lack a protocol cell"
    return float(np.exp(np.log(cells["final_reward"].to_numpy(dtype=float)).mean()))


def read_runs(folders) -> pd.DataFrame:
    """One row per finished run of the protocol's cells under the folders: engine, unit, hand, cpg, seed,
    final_reward (result.json's: the run's own final fraction)."""
    rows = []
    for folder in folders:
        if not Path(folder).is_dir():
            raise BadInput(f"{folder}: no such folder")
        for res in sorted(Path(folder).rglob(RESULT)):
            cfg_file = first_launch_file(res.parent, "config.yaml")
            if not cfg_file.is_file():
                continue
            cfg = yaml.load(cfg_file.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
            obj, task = cfg.get("object", {}), cfg.get("task", {})
            row = {"engine": cfg.get("physics", {}).get("engine", "pybullet"), "unit": task.get("reward_unit", "rad"),
                   "hand": cfg.get("hand", {}).get("name"), "cpg": cfg.get("cpg", {}).get("name"),
                   "seed": cfg.get("seed"), "path": str(res.parent)}
            if not (obj.get("name") == OBJECT and row["hand"] in HANDS and row["cpg"] in CPGS
                    and row["seed"] in SEEDS and cfg.get("trials") == TRIALS and row["engine"] in ENGINES
                    and cfg.get("learner", {}).get("name") == "actor_critic"
                    and float(obj.get("hinge_friction", 0.0)) == HINGE_FRICTION
                    and float(task.get("reward_scale", 1.0)) == 1.0 and row["unit"] in UNITS):
                continue
            row["final_reward"] = float(json.loads(res.read_text())["final_reward"])
            rows.append(row)
    runs = pd.DataFrame(rows, columns=["engine", "unit", "hand", "cpg", "seed", "path", "final_reward"])
    if runs.empty:
        raise BadInput(f"no run of the protocol's cells under {', '.join(map(str, folders))}")
    key = ["engine", "unit", "hand", "cpg", "seed"]
    dup = runs[runs.duplicated(key, keep=False)]
    for _, same in dup.groupby(key):
        if same["final_reward"].nunique() > 1:
            raise BadInput(f"two runs of one cell differ: {' and '.join(same['path'])}")
    return runs.drop_duplicates(key).reset_index(drop=True)


def unit_scores(runs: pd.DataFrame, paper: float) -> pd.DataFrame:
    """Per engine × unit: the runs in (of RUNS_PER_UNIT), G (geometric mean over hand × CPG of the seed
    means) and s = |ln(G / P)|; G and s only where every run is in."""
    rows = []
    for engine in ENGINES:
        for unit in UNITS:
            sub = runs[(runs["engine"] == engine) & (runs["unit"] == unit)]
            row = {"engine": engine, "unit": unit, "runs": len(sub), "G": np.nan, "s": np.nan}
            if len(sub) == RUNS_PER_UNIT:
                cell_means = sub.groupby(["hand", "cpg"])["final_reward"].mean().to_numpy()
                row["G"] = float(np.exp(np.log(cell_means).mean()))
                row["s"] = abs(math.log(row["G"] / paper))
            rows.append(row)
    return pd.DataFrame(rows)


def choose(scores: pd.DataFrame) -> tuple[str | None, str]:
    """The rule: the lowest pooled score S_u (mean of the engines' s_u); a near tie (the two lowest
    within NEAR_TIE) goes to the earlier unit of UNITS. -> (unit or None while incomplete, reason)."""
    if scores["s"].isna().any():
        missing = scores[scores["s"].isna()]
        return None, "incomplete: " + ", ".join(f"{r.engine} {r.unit} {r.runs}/{RUNS_PER_UNIT}"
                                                for r in missing.itertuples())
    pooled = scores.groupby("unit")["s"].mean().reindex(list(UNITS)).sort_values(kind="stable")
    first, second = pooled.index[0], pooled.index[1]
    if pooled[second] - pooled[first] < NEAR_TIE:
        pick = min(first, second, key=UNITS.index)
        return pick, (f"near tie: S {first} {pooled[first]:.3f}, {second} {pooled[second]:.3f} "
                      f"(within {NEAR_TIE}); {pick} goes first")
    return first, f"lowest pooled score: S {first} {pooled[first]:.3f}, next {second} {pooled[second]:.3f}"


def report(scores: pd.DataFrame, paper: float) -> str:
    lines = [f"P (the paper's geometric mean on the cells) = {paper:.3f}", "",
             "| engine | unit | runs | G | s = abs(ln G/P) |", "|---|---|---|---|---|"]
    for r in scores.itertuples():
        g = "—" if np.isnan(r.G) else f"{r.G:.3f}"
        s = "—" if np.isnan(r.s) else f"{r.s:.3f}"
        lines.append(f"| {r.engine} | {r.unit} | {r.runs}/{RUNS_PER_UNIT} | {g} | {s} |")
    if not scores["s"].isna().any():
        pooled = scores.groupby("unit")["s"].mean()
        lines += ["", "pooled S: " + ", ".join(f"{u} {pooled[u]:.3f}" for u in UNITS)]
        for engine in ENGINES:
            own = scores[scores["engine"] == engine].set_index("unit")["s"]
            lines.append(f"{engine}'s own pick (no criterion): {own.idxmin()}")
    unit, why = choose(scores)
    lines += ["", f"choice: {unit or 'none yet'} ({why})"]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", help="folders holding run folders (searched recursively)")
    args = ap.parse_args(argv)
    try:
        assert set(UNITS) <= set(REWARD_UNITS), "a candidate unit is not a task.reward_unit"
        paper = paper_scale()
        print(report(unit_scores(read_runs(args.folders), paper), paper))
    except BadInput as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
