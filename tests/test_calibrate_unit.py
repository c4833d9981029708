"""The reward unit's second protocol (scripts/calibrate_unit.py, docs/calibration.md): its rule on scores
whose answer is known, its score on runs whose geometric mean is known, its reader on run folders, and
its rad row on the committed grids against the analysis's own reading of the same runs."""
from __future__ import annotations

import importlib.util
import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from cpg_lab.config.compose import compose_config

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("calibrate_unit", ROOT / "scripts" / "calibrate_unit.py")
cu = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cu)


def scores(**s) -> pd.DataFrame:
    """Scores per engine × unit from {unit: (s_pybullet, s_mujoco)}; a None is a unit still missing runs."""
    rows = [{"engine": e, "unit": u, "runs": cu.RUNS_PER_UNIT if v[i] is not None else 3, "G": np.nan,
             "s": np.nan if v[i] is None else v[i]} for u, v in s.items() for i, e in enumerate(cu.ENGINES)]
    return pd.DataFrame(rows)


def test_the_rule_takes_the_lowest_pooled_score_and_settles_the_engines_disagreement():
    # PyBullet alone would take rad_per_s, MuJoCo turn; pooled, turn (0.35) beats rad_per_s (0.50)
    unit, why = cu.choose(scores(rad=(1.3, 1.5), turn=(0.4, 0.3), rad_per_s=(0.2, 0.8)))
    assert unit == "turn" and why.startswith("lowest pooled score")


@pytest.mark.parametrize("s, pick", [
    (dict(rad=(0.40, 0.40), turn=(0.35, 0.35), rad_per_s=(1.0, 1.0)), "rad"),        # the incumbent stays
    (dict(rad=(1.0, 1.0), turn=(0.45, 0.45), rad_per_s=(0.40, 0.40)), "turn"),       # turn before rad_per_s
    (dict(rad=(1.0, 1.0), turn=(0.55, 0.55), rad_per_s=(0.40, 0.40)), "rad_per_s"),  # 0.15 apart: no tie
])
def test_a_near_tie_goes_to_the_earlier_unit(s, pick):
    assert cu.choose(scores(**s))[0] == pick


def test_no_choice_while_a_unit_misses_a_run_on_either_engine():
    unit, why = cu.choose(scores(rad=(0.1, 0.1), turn=(0.2, None), rad_per_s=(0.3, 0.3)))
    assert unit is None and "mujoco turn 3/24" in why


def synthetic_runs(factor: dict) -> pd.DataFrame:
    """Every protocol run on both engines; unit u's rewards are the paper's scale × factor[u], the seeds
    spread by ×(0.8, 1, 1.25) and the cells by known multipliers whose geometric mean is 1."""
    cell_mult = dict(zip(itertools.product(cu.HANDS, cu.CPGS), [4.0, 0.25, 2.0, 0.5, 1.0, 1.0, 3.0, 1 / 3]))
    rows = []
    for engine, unit, (hand, cpg), (seed, spread) in itertools.product(
            cu.ENGINES, cu.UNITS, cell_mult, zip(cu.SEEDS, (0.8, 1.0, 1.25))):
        rows.append({"engine": engine, "unit": unit, "hand": hand, "cpg": cpg, "seed": seed,
                     "final_reward": factor[unit] * cell_mult[hand, cpg] * spread})
    return pd.DataFrame(rows)


def test_the_score_is_the_log_ratio_of_the_geometric_mean_of_seed_means():
    paper = cu.paper_scale()
    got = cu.unit_scores(synthetic_runs({"rad": 6.0 * paper, "turn": paper, "rad_per_s": 2.0 * paper}), paper)
    seed_mean = (0.8 + 1.0 + 1.25) / 3  # each cell's mean over its seeds; the cells' multipliers cancel
    want = {"rad": math.log(6.0 * seed_mean), "turn": math.log(seed_mean), "rad_per_s": math.log(2.0 * seed_mean)}
    for r in got.itertuples():
        assert r.runs == cu.RUNS_PER_UNIT and r.s == pytest.approx(abs(want[r.unit]), rel=1e-12)
    assert cu.choose(got)[0] == "turn"


def test_the_papers_scale_is_the_geometric_mean_of_its_small_sphere_rewards():
    icub, dlr = (3.98, 3.79, 4.50, 5.68), (0.74, 0.86, 1.20, 1.02)  # Tables 3 and 4, small sphere, S M C H
    assert cu.paper_scale() == pytest.approx(math.prod(icub + dlr) ** (1 / 8), rel=1e-12)


def write_run(folder: Path, final_reward: float, **cfg) -> None:
    base = {"hand": {"name": "dlr"}, "object": {"name": "sphere_small", "hinge_friction": 0.01},
            "task": {"reward_unit": "turn", "reward_scale": 1.0}, "physics": {"engine": "mujoco"},
            "cpg": {"name": "C"}, "learner": {"name": "actor_critic"}, "seed": 1, "trials": 5000}
    for key, value in cfg.items():
        head, _, tail = key.partition(".")
        base[head] = {**base[head], tail: value} if tail else value
    (folder / "run_config").mkdir(parents=True)
    (folder / "run_config" / "config.yaml").write_text(yaml.safe_dump(base))
    (folder / "result.json").write_text(json.dumps({"final_reward": final_reward}))


def test_the_reader_keeps_the_protocols_runs_only_and_refuses_two_different_copies(tmp_path):
    write_run(tmp_path / "a" / "one", 1.5)
    write_run(tmp_path / "b" / "one", 1.5)                                   # the same run, copied: once
    write_run(tmp_path / "a" / "large", 9.0, **{"object.name": "sphere_large"})
    write_run(tmp_path / "a" / "short", 9.0, trials=300)
    write_run(tmp_path / "a" / "free", 9.0, **{"object.hinge_friction": 0.0})
    write_run(tmp_path / "a" / "scaled", 9.0, **{"task.reward_scale": 2.0})
    runs = cu.read_runs([tmp_path / "a", tmp_path / "b"])
    assert runs[["engine", "unit", "hand", "cpg", "seed", "final_reward"]].values.tolist() == [
        ["mujoco", "turn", "dlr", "C", 1, 1.5]]
    write_run(tmp_path / "c" / "one", 1.6)
    with pytest.raises(cu.BadInput, match="two runs of one cell differ"):
        cu.read_runs([tmp_path / "a", tmp_path / "c"])


@pytest.mark.parametrize("args, needle", [(["no/such/folder"], "no/such/folder: no such folder"),
                                          (["conf"], "no run of the protocol's cells under conf")])
def test_bad_input_is_one_line_and_exit_2(args, needle):
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "calibrate_unit.py"), *args],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and res.stderr.strip().splitlines() == [f"error: {needle}"], res.stderr


@pytest.mark.parametrize("grid, engine", [("paper_grid_rad", "pybullet"), ("paper_grid_rad_mujoco", "mujoco")])
def test_the_rad_row_on_the_committed_grid_is_the_analysis_reading(grid, engine):
    from analysis.loading import load_runs
    dirs = sorted((ROOT / "results" / grid).glob("paper_*/cpg=*,object=sphere_small,seed=[012]"))
    assert len(dirs) == cu.RUNS_PER_UNIT
    row = cu.unit_scores(cu.read_runs([ROOT / "results" / grid]), cu.paper_scale())
    row = row[(row.engine == engine) & (row.unit == "rad")].iloc[0]
    # the final reward from the downsampled trials themselves: means of 25-trial means, equal to rounding
    loaded = load_runs(dirs, quiet=True).runs
    cells = loaded.groupby(["hand", "cpg"])["final_reward"].mean()
    assert row.runs == cu.RUNS_PER_UNIT and row.G == pytest.approx(np.exp(np.log(cells).mean()), rel=1e-7)


PROTOCOL_RUNS = [ROOT / "results" / "reward_unit", ROOT / "results" / "reward_unit_mujoco",
                 ROOT / "results" / "paper_grid_rad", ROOT / "results" / "paper_grid_rad_mujoco"]


def test_the_default_unit_is_what_the_rule_chooses_from_the_committed_runs():
    """The second protocol's rule re-applied to its committed runs, every cell in on both engines, gives
    the unit conf/config.yaml sets on either engine."""
    scores = cu.unit_scores(cu.read_runs(PROTOCOL_RUNS), cu.paper_scale())
    assert (scores.runs == cu.RUNS_PER_UNIT).all(), scores
    unit, why = cu.choose(scores)
    assert unit is not None, why
    assert {compose_config([f"physics={e}"]).task.reward_unit for e in cu.ENGINES} == {unit}
