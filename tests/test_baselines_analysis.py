"""analysis/baselines.py on run folders whose answers are known before it reads them: the t interval,
the bins of the curves (from full trials and from a small copy's rows), which runs the protocol
compares, and docs/baselines.md's answer — holds, fails, undecided — over its four cells."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import synthetic_runs as syn
from analysis import baselines as bl
from cpg_lab.baselines.ppo import write_run as write_ppo_run
from cpg_lab.records import REWARD, ROWS_COLUMN, TRIAL

T_975_DF2 = 4.302652729911275   # Student's t, 97.5% quantile, 2 degrees of freedom (tables)
N = 40                          # trials a synthetic run


def test_the_interval_is_students_over_the_seeds():
    mean, lo, hi = bl.interval([1.0, 2.0, 3.0])
    assert mean == 2.0 and hi - mean == pytest.approx(T_975_DF2 / math.sqrt(3)) and mean - lo == pytest.approx(hi - mean)
    assert all(math.isnan(v) for v in bl.interval([5.0])[1:])


def test_bins_of_full_trials_and_of_a_small_copys_rows_agree():
    full = pd.DataFrame({TRIAL: np.arange(100), REWARD: np.arange(100, dtype=float)})
    copy = pd.DataFrame({TRIAL: [0, 25, 50, 75], REWARD: [12.0, 37.0, 62.0, 87.0], ROWS_COLUMN: 25})
    for frame in (full, copy):
        b = bl.binned(frame)
        assert list(b["bin"]) == [0, 25, 50, 75] and list(b[REWARD]) == [12.0, 37.0, 62.0, 87.0]


def grid(root, ppo_final, cpg_final=10.0, spread=0.5):
    """The protocol's runs: per cell, the actor-critic's CPG-H and CPG-C and CMA-ES's CPG-C at
    `cpg_final` (CPG-H highest by 1), PPO at ppo_final[cell]; seed s adds (s − 1)·spread. Plus two runs
    the protocol leaves out (PyBullet, seed 3)."""
    for hand, obj in bl.CELLS:
        shape, size = obj.split("_")
        for s in bl.SEEDS:
            for learner, cpg, bump in (("actor_critic", "H", 1.0), ("actor_critic", "C", 0.0), ("cma_es", "C", 0.0)):
                syn.write_run(root / f"{learner}_{cpg}_{hand}_{obj}_{s}", hand, shape, size, cpg, s, N, learner=learner,
                              physics_cfg={"engine": "mujoco"}, rewards=np.full(N, cpg_final + bump + (s - 1) * spread))
            write_ppo_run(root / "ppo" / f"hand={hand},object={obj},seed={s}",
                          np.full(N, ppo_final[hand, obj] + (s - 1) * spread), s,
                          [f"hand={hand}", f"object={obj}", "physics=mujoco"])
    syn.write_run(root / "pybullet", "icub", "sphere", "small", "H", 0, N, rewards=np.full(N, 99.0))
    syn.write_run(root / "seed3", "icub", "sphere", "small", "H", 3, N, physics_cfg={"engine": "mujoco"},
                  rewards=np.full(N, 99.0))


@pytest.mark.parametrize("case, ppo, answer", [
    ("holds", {c: 2.0 for c in bl.CELLS}, "holds"),
    ("fails", {**{c: 2.0 for c in bl.CELLS}, ("dlr", "cube_large"): 30.0}, "fails"),
    ("undecided", {**{c: 2.0 for c in bl.CELLS}, ("icub", "cube_large"): 11.0}, "undecided"),
])
def test_the_protocols_answer_over_its_four_cells(tmp_path, case, ppo, answer):
    grid(tmp_path, ppo)
    table, overall = bl.report([tmp_path], tmp_path / "out")
    assert overall == answer
    assert len(table) == 16 and set(table["n_seeds"]) == {3}           # the left-out runs are not read
    h = table[(table["hand"] == "icub") & (table["object"] == "sphere_small") & (table["learner"] == "actor-critic CPG-H")].iloc[0]
    assert h["mean"] == pytest.approx(11.0) and h["ci_hi"] - 11.0 == pytest.approx(T_975_DF2 * 0.5 / math.sqrt(3))
    cells, _ = bl.verdicts(table)
    assert set(cells["best_cpg"]) == {"actor-critic CPG-H"} and list(cells["best_mean"]) == pytest.approx([11.0] * 4)
    md = (tmp_path / "out" / "baselines.md").read_text()
    assert f"**{answer}**" in md and (tmp_path / "out" / "baselines.png").stat().st_size > 0
    curve = pd.read_csv(tmp_path / "out" / "baselines_curves.csv")
    assert set(curve["learner"]) == set(bl.LEARNERS) and set(curve["n_seeds"]) == {3}
    ppo_cell = curve[(curve["learner"] == bl.PPO) & (curve["hand"] == "dlr") & (curve["object"] == "cube_large")]
    assert list(ppo_cell["bin"]) == [0, 25] and list(ppo_cell["lo"]) == pytest.approx([ppo["dlr", "cube_large"] - 0.5] * 2)


def test_a_cell_without_ppo_is_undecided(tmp_path):
    grid(tmp_path, {c: 2.0 for c in bl.CELLS})
    import shutil
    shutil.rmtree(tmp_path / "ppo")
    table, overall = bl.report([tmp_path], tmp_path / "out")
    cells, _ = bl.verdicts(table)
    assert overall == "undecided" and set(cells["verdict"]) == {"undecided"}


def test_a_missing_root_is_one_line(tmp_path, capsys):
    assert bl.main([str(tmp_path / "nope")]) == 2
    assert capsys.readouterr().err.strip() == f"baselines: {tmp_path / 'nope'}: no such folder"
