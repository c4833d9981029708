"""analysis/hinge_stability.py: runs whose damped hinge the physics step cannot carry are judged by the check that
refuses such a damping today (cpg_lab.model.objects), from each run's own config, and are left out of the claims;
analysis/falls.py: the runs that fell, counted per experiment folder."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(Path(__file__).resolve().parent)]

import synthetic_runs as syn  # noqa: E402
from conftest import compose_config  # noqa: E402

import analysis  # noqa: E402
from analysis import claims, falls, hinge_stability as hs  # noqa: E402
from analysis import claims_over_seeds as cos  # noqa: E402

DENSITY = 500.0


def cube_inertia(edge):      # m a² / 6
    return DENSITY * edge**3 * edge**2 / 6


def sphere_inertia(r):       # 2/5 m r²
    return 0.4 * DENSITY * 4 / 3 * math.pi * r**3 * r**2


@pytest.mark.parametrize("hand, obj, damping, inertia, valid", [
    ("icub", "cube_small", 1e-2, cube_inertia(0.028), False),         # x = 17.4: grows
    ("dlr", "cube_small", 1e-3, cube_inertia(0.028), False),          # x = 3.5 at the DLR's 5 ms
    ("icub", "sphere_large", 1e-2, sphere_inertia(0.036), True),      # x = 0.49, just inside
    ("dlr", "sphere_large", 1e-2, sphere_inertia(0.036), False),      # x = 0.99
    ("icub", "sphere_small", 1e-3, sphere_inertia(0.028), True)])
def test_a_runs_damper_is_judged_by_todays_refusal(hand, obj, damping, inertia, valid):
    cfg = compose_config([f"hand={hand}", f"object={obj}", f"object.hinge_damping={damping}"])
    dt = {"icub": 0.0025, "dlr": 0.005}[hand]   # 10 ms over conf/physics/pybullet.yaml's 4 and 2 sub-steps
    row = hs.hinge_stability(cfg)
    assert row["engine"] == "pybullet" and row["physics_dt"] == pytest.approx(dt)
    assert row["inertia"] == pytest.approx(inertia) and row["damping_step"] == pytest.approx(dt * damping / inertia)
    assert row["valid"] is valid
    assert row["reason"].startswith(f"object.hinge_damping={damping}: dt·c/I = ") if not valid else row["reason"] == ""


def test_the_spin_after_one_step():
    assert [hs.spin_after_step(x) for x in (0.0, 0.3, 1.5, 3.0)] == ["kept", "decays", "reverses", "grows and reverses"]


def test_mujoco_takes_the_damping_implicitly():
    cfg = compose_config(["physics=mujoco", "object=cube_small", "object.hinge_damping=0.01"])
    row = hs.hinge_stability(cfg)
    assert row["engine"] == "mujoco" and row["valid"] and np.isnan(row["damping_step"])


@pytest.fixture(scope="module")
def damped_runs(tmp_path_factory):
    """Both hands × small cube, large sphere × S, C, H × seeds 0, 1, free and at 1e-2, each hand at its
    own physics step: at 1e-2 the cubes of both hands and the DLR's large sphere are invalid."""
    root = tmp_path_factory.mktemp("damped")
    job = 0
    for damping in (0.0, 1e-2):
        for hand, substeps in (("icub", 4), ("dlr", 2)):
            for shape, size in (("cube", "small"), ("sphere", "large")):
                for cpg in ("S", "C", "H"):
                    for seed in (0, 1):
                        r = {"S": 1.0, "C": 3.0, "H": 2.0}[cpg] * (1 - np.exp(-np.arange(100) / 10.0))
                        syn.write_run(root / str(job), hand, shape, size, cpg, seed, 100, rollout_trials=[], rewards=r,
                                      physics_cfg={"pybullet": {"substeps": {hand: substeps}}},
                                      object_cfg={"hinge_damping": damping})
                        job += 1
    return analysis.load_runs(root, quiet=True)


def test_the_invalid_runs_are_left_out_of_the_claims(damped_runs, tmp_path):
    stab = hs.hinge_stability_table(damped_runs)
    assert len(stab) == 24 and (stab["hinge_damping"] == 1e-2).all()     # only the damped runs are judged
    bad = stab[~stab["valid"]]
    assert sorted({(r.hand, r.object) for r in bad.itertuples()}) == [("dlr", "cube_small"), ("dlr", "sphere_large"),
                                                                      ("icub", "cube_small")]
    assert len(hs.valid_runs(damped_runs, stab).runs) == 48 - 18
    done = analysis.draw_all(damped_runs, tmp_path, window=1, details=False, quiet=True, formats=("png",))
    assert len(pd.read_csv(tmp_path / "hinge_stability.csv")) == 24
    for table in tmp_path.glob("*.csv"):     # a split key that is also a table's own column is written once
        header = table.read_text().splitlines()[0].split(",")
        assert len(header) == len(set(header)), (table.name, header)
    c = done["claims"]["data"]
    free, damped = c[c["hinge_damping"] == 0.0].set_index("check"), c[c["hinge_damping"] == 1e-2].set_index("check")
    worst = claims.s_worst_check("icub")
    assert (free.loc[worst, "of"], damped.loc[worst, "of"]) == (2, 1)     # the damped iCub cube left out
    assert claims.s_worst_check("dlr") in free.index and claims.s_worst_check("dlr") not in damped.index
    note = "Left out: 18 runs on a damped hinge"
    assert note in (tmp_path / "claims.md").read_text() and note in (tmp_path / "claims_over_seeds.md").read_text()
    # over seeds, the left-out cells are still asked of: their units have no seeds
    u = done["claim_comparisons"]["data"]
    u = u[u["hinge_damping"] == 1e-2].set_index(["check", "unit"])
    assert (u.loc[(worst, "small cube"), "verdict"], u.loc[(worst, "small cube"), "n_seeds"]) == (cos.TOO_FEW, 0)
    assert u.loc[(claims.s_worst_check("dlr"), "large sphere"), "verdict"] == cos.TOO_FEW
    # the final-reward table still shows what every run did
    t = done["final_reward_table"]["data"]
    assert t.loc[(t["hinge_damping"] == 1e-2) & (t["object"] == "cube_small"), "n"].tolist() == [2] * 6


def test_no_damped_run_no_file(tmp_path):
    syn.write_run(tmp_path / "0", "icub", "sphere", "small", "S", 0, 40, rollout_trials=[])
    runs = analysis.load_runs(tmp_path, quiet=True)
    assert hs.hinge_stability_table(runs).empty and hs.valid_runs(runs, hs.hinge_stability_table(runs)) is runs
    assert hs.left_out_note(hs.hinge_stability_table(runs)) == ""


# --- falls over every experiment -----------------------------------------------------------------

def write_experiment(root: Path, name: str, fell_seeds=(), seeds=(0, 1), identity=None):
    """Runs of one experiment folder: CPG-C on the iCub's small cube; ``fell_seeds`` learn to 10 then earn
    0 from trial 60 on; ``identity``: the content of run_config/identity.yaml (its numbers' key)."""
    for seed in seeds:
        r = 10 * (1 - np.exp(-np.arange(100) / 10.0))
        if seed in fell_seeds:
            r[60:] = 0.0
        d = syn.write_run(root / name / str(seed), "icub", "cube", "small", "C", seed, 100, rollout_trials=[], rewards=r)
        if identity is not None:
            (d / "run_config").mkdir(exist_ok=True)
            (d / "run_config" / "identity.yaml").write_text(f"{identity}\nseed: {seed}\n")


def test_falls_are_counted_per_experiment_and_once_in_all(tmp_path):
    write_experiment(tmp_path, "a_grid", fell_seeds=(1,), seeds=(0, 1, 2))
    write_experiment(tmp_path, "b_ablation", identity="cpg: C")
    write_experiment(tmp_path, "c_copy", identity="cpg: C")              # the same runs as b_ablation
    syn.write_run(tmp_path / "b_ablation" / "9", "icub", "cube", "small", "S", 9, 100, rollout_trials=[], finished=False)
    (tmp_path / "notes").mkdir()
    per_run, loaded = falls.experiment_speed_tables(tmp_path, window=1)
    t = falls.fall_counts(per_run, loaded).set_index("experiment")
    assert list(t.index) == ["a_grid", "b_ablation", "c_copy", falls.TOTAL]
    assert t.loc["a_grid", ["runs", "counted", "not_counted", "fell"]].tolist() == [3, 3, 0, 1]
    assert t.loc["a_grid", "fallen"] == "icub cube_small C seed 1 (trial 61)"
    assert t.loc["b_ablation", ["runs", "counted", "not_counted", "fell"]].tolist() == [3, 2, 1, 0]
    assert t.loc[falls.TOTAL, ["runs", "counted", "not_counted", "fell"]].tolist() == [6, 5, 1, 1]
    assert t.loc[falls.TOTAL, "fallen"] == "2 run(s) in two experiments counted once"
    p = subprocess.run([sys.executable, "-m", "analysis.falls", str(tmp_path), "--window", "1", "--csv",
                        str(tmp_path / "falls.csv")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "| a_grid | 1 | 3 | 0 | icub cube_small C seed 1 (trial 61) |" in p.stdout
    assert len(pd.read_csv(tmp_path / "falls.csv")) == 4
    bad = subprocess.run([sys.executable, "-m", "analysis.falls", str(tmp_path / "none")], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stderr.strip().endswith("no such folder")
