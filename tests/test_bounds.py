"""analysis/bounds.py: Table 5 number for number (a swing's minimum, maximum, length, samples at the bounds) on the
paper's own table and on rollouts whose out vector is known; the learned parameters pinned at a range bound, from a
rollout's recorded y and from the final trials' decoded parameters."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(Path(__file__).resolve().parent)]

import synthetic_runs as syn  # noqa: E402
from conftest import compose_config  # noqa: E402

import analysis  # noqa: E402
from analysis import bounds, measures, paper_values  # noqa: E402
from cpg_lab import records  # noqa: E402
from cpg_lab.cpg.network import CPGNetwork  # noqa: E402


def test_swing_numbers():
    n = bounds.swing_numbers([0.0, 0.02, 0.5, 0.96, 1.0, 1.0, 0.06])
    assert n == {"minimum": 0.0, "maximum": 1.0, "samples_per_swing": 7, "near_0": 2, "near_1": 3, "at_0": 1, "at_1": 2}


def test_the_papers_table5_numbers():
    t5 = paper_values.table5()
    p = bounds.paper_table5_numbers().set_index("object")
    for col in ("sphere_small", "sphere_medium", "sphere_large"):
        v = t5[col].tolist()
        assert p.loc[col, "minimum"] == min(v) and p.loc[col, "maximum"] == max(v)
        assert p.loc[col, "samples_per_swing"] == len(v) == 18
        assert p.loc[col, "near_1"] == sum(x >= 0.95 for x in v) and p.loc[col, "near_0"] == 0
        assert p.loc[col, "at_0"] == p.loc[col, "at_1"] == 0
    assert p.loc["sphere_small", ["minimum", "maximum", "near_1"]].tolist() == [0.12, 0.97, 2]


# one period of a clipped swing: a peak held at 1 for four samples, three at 0
PERIOD = [0.5, 1.0, 1.0, 1.0, 1.0, 0.6, 0.2, 0.0, 0.0, 0.0, 0.3]


def write_out_vector(run_dir: Path, out: np.ndarray) -> None:
    f = next((run_dir / "rollouts").glob("trial_*.parquet"))
    ro = pd.read_parquet(f)
    ro["out.FE_I"] = out[:len(ro)].astype(np.float32)
    ro.to_parquet(f, index=False)


def test_table5_reads_every_finished_seed_of_the_dlr_spheres_cpg_h(tmp_path):
    out = np.tile(PERIOD, 30)
    for job, (cpg, seed, finished) in enumerate([("H", 0, True), ("H", 1, True), ("H", 2, False), ("C", 0, True)]):
        d = syn.write_run(tmp_path / str(job), "dlr", "sphere", "small", cpg, seed, 40, rollout_trials=[19],
                          finished=finished)
        write_out_vector(d, out if cpg == "H" else np.zeros(300))
    syn.write_run(tmp_path / "icub", "icub", "sphere", "small", "H", 0, 40, rollout_trials=[19])
    t = bounds.table5_comparison(analysis.load_runs(tmp_path, quiet=True))
    assert t.attrs["hand"] == "dlr" and t.attrs["cpg"] == "H"
    ours = t[t["source"] == "run"]
    assert ours["seed"].tolist() == [0, 1] and set(ours["object"]) == {"sphere_small"}
    # from the first 1 (the swing's peak) to the next: 1 1 1 1 0.6 0.2 0 0 0 0.3 0.5
    row = ours.iloc[0]
    assert row[bounds.SWING_COLUMNS].tolist() == [0.0, 1.0, 11, 3, 4, 3, 4]
    assert t["source"].tolist()[:2] == ["paper", "run"] and (t["source"] == "paper").sum() == 3
    md = bounds.table5_markdown(t)
    assert "| small sphere | paper | 0.12 | 0.97 | 18 | 0 | 2 | 0 | 0 |" in md
    assert "| small sphere | seed 0 | 0.00 | 1.00 | 11 | 3 | 4 | 3 | 4 |" in md


def test_table5_ranges_over_seeds_per_sphere_and_engine():
    """The over-seeds table: the lowest and highest of each swing number per sphere and source, one
    number where they are equal, the seeds counted; the paper's row its own."""
    paper = bounds.paper_table5_numbers().iloc[:1].assign(engine=None)
    swings = [("pybullet", 0, [0.2, 1.0, 23, 0, 11, 0, 10]), ("pybullet", 1, [0.18, 1.0, 24, 0, 12, 0, 9]),
              ("mujoco", 0, [0.1, 0.99, 7, 0, 1, 0, 0])]
    ours = pd.DataFrame([{"object": "sphere_small", "size": "small", "shape": "sphere", "source": "run",
                          "engine": e, "seed": k, **dict(zip(bounds.SWING_COLUMNS, v))} for e, k, v in swings])
    t = pd.concat([paper, ours], ignore_index=True)
    r = bounds.table5_ranges(t).set_index("source")
    assert r["n"].to_dict() == {"paper": 1, "pybullet": 2, "mujoco": 1}
    assert r.loc["pybullet", ["minimum_lo", "minimum_hi", "at_1_lo", "at_1_hi"]].tolist() == [0.18, 0.2, 9, 10]
    md = bounds.table5_markdown(t)
    assert "| small | paper (1) | 0.12 | 0.97 | 18 | 0 | 2 | 0 | 0 |" in md
    assert "| small | pybullet (2) | 0.18–0.20 | 1.00 | 23–24 | 0 | 11–12 | 0 | 9–10 |" in md
    assert "| small | mujoco (1) | 0.10 | 0.99 | 7 | 0 | 1 | 0 | 0 |" in md
    one_engine = bounds.table5_ranges(pd.concat([paper, ours.iloc[:2]], ignore_index=True))
    assert one_engine["source"].tolist() == ["paper", "ours"]


def test_without_a_rollout_only_the_papers_rows(tmp_path):
    syn.write_run(tmp_path / "0", "dlr", "sphere", "small", "H", 0, 40, rollout_trials=[])
    t = bounds.table5_comparison(analysis.load_runs(tmp_path, quiet=True))
    assert set(t["source"]) == {"paper"}


def autocorrelation_period(out, skip=100) -> float:
    """An estimate of out's period independent of the mean's crossings: the first peak of its
    autocorrelation (each lag's mean product, so long lags are not shrunk), refined by a parabola."""
    y = np.asarray(out, dtype=float)[skip:]
    y = y - y.mean()
    ac = np.array([np.dot(y[:len(y) - k], y[k:]) / (len(y) - k) for k in range(len(y) // 2)])
    first_negative = int(np.flatnonzero(ac < 0)[0])
    k = next(k for k in range(first_negative, len(ac) - 1) if ac[k] > 0 and ac[k - 1] < ac[k] >= ac[k + 1])
    a, b, c = ac[k - 1:k + 2]
    return k + 0.5 * (a - c) / (a - 2 * b + c)


def test_autocorrelation_period_of_a_known_sine():
    assert autocorrelation_period(0.5 + 0.4 * np.sin(2 * np.pi * np.arange(300) / 23.6)) == pytest.approx(23.6, abs=0.1)


@pytest.mark.parametrize("grid", ["paper_grid_rad", "paper_grid_rad_mujoco", "paper_grid_mujoco"])
def test_table5_swings_of_the_committed_grids_are_the_signals_period(grid):
    """Every seed of the committed grids' Table 5 cell (DLR/HIT II, spheres, CPG-H, the last rollout):
    the swing one_swing reads is the signal's period by the autocorrelation within 3 samples."""
    folders = sorted((ROOT / "results" / grid).glob("paper_dlr*/cpg=H,object=sphere_*,seed=*/rollouts"))
    assert len(folders) == 15
    for folder in folders:
        out = pd.read_parquet(sorted(folder.glob("trial_*.parquet"))[-1], columns=["out.FE_I"])["out.FE_I"]
        seg, _start, _imin = measures.one_swing(out.to_numpy())
        assert abs(len(seg) - autocorrelation_period(out)) <= 3, folder.parent.name


# --- learned parameters at a bound --------------------------------------------------------------

def cpg_node(name: str) -> dict:
    return OmegaConf.to_container(compose_config([f"cpg={name}"]).cpg, resolve=True)


def test_the_networks_ranges_are_where_y_0_and_1_decode():
    net = CPGNetwork.from_config(cpg_node("H"), records.DOF_SLOTS)
    r = net.ranges()
    assert list(r) == list(net.output_names)
    lo, hi = net.decode(np.zeros(net.n_outputs)), net.decode(np.ones(net.n_outputs))
    for n, (a, b) in r.items():
        if not n.startswith("gate."):
            assert (lo[n], hi[n]) == (a, b)
    assert r["C.nu"] == (0.0, 6.0) and r["C.phi12"] == (-3.0, 3.0) and r["gate.S"] == (0.0, 1.0)


def test_learned_parameters_from_a_rollout_and_from_the_final_trials():
    net = CPGNetwork.from_config(cpg_node("S"), records.DOF_SLOTS)
    assert net.output_names == ("S.nu", "S.R1", "S.C1")
    source, y = bounds.learned_parameters(net, [0.01, 0.5, 0.97], pd.DataFrame())
    assert source == bounds.ROLLOUT and y == {"S.nu": 0.01, "S.R1": 0.5, "S.C1": 0.97}
    assert bounds.pinned_shares(y) == {"n_parameters": 3, "near_low": pytest.approx(1 / 3), "near_high": pytest.approx(1 / 3),
                                       "pinned": pytest.approx(2 / 3), "pinned_nu": 1.0, "pinned_R": 0.0,
                                       "pinned_C": 1.0, "pinned_phi": pytest.approx(np.nan, nan_ok=True)}
    # 100 trials: the last 5 decide (nu 5.94 of [0, 6], R 0.5, C 0.04 of [0, 2]); the earlier ones would not
    trials = pd.DataFrame({"S.nu": [3.0] * 95 + [5.94] * 5, "S.R1": [0.99] * 95 + [0.5] * 5,
                           "S.C1": [1.0] * 95 + [0.04] * 5})
    source, y = bounds.learned_parameters(net, None, trials)
    assert source == bounds.FINAL_TRIALS
    assert y == {"S.nu": pytest.approx(0.99), "S.R1": pytest.approx(0.5), "S.C1": pytest.approx(0.02)}
    h = CPGNetwork.from_config(cpg_node("H"), records.DOF_SLOTS)
    _, y = bounds.learned_parameters(h, np.full(h.n_outputs, 0.5), pd.DataFrame())
    assert len(y) == h.n_outputs - 3 and not any(n.startswith("gate.") for n in y)   # the gates are not counted


def test_pinned_parameters_of_runs_and_their_share_per_hand_and_cpg(tmp_path):
    """Two iCub CPG-S runs: seed 0 with a rollout's y (2 of 3 at a bound), seed 1 from its trials (1 of 3)."""
    s = cpg_node("S")
    a = syn.write_run(tmp_path / "0", "icub", "sphere", "small", "S", 0, 40, rollout_trials=[39], cpg_cfg=s)
    f = next((a / "rollouts").glob("trial_*.parquet"))
    f.with_suffix(".json").write_text(json.dumps(records.rollout_parameters(39, "sphere_small", [0.01, 0.5, 0.97], {})))
    b = syn.write_run(tmp_path / "1", "icub", "sphere", "small", "S", 1, 40, rollout_trials=[], cpg_cfg=s)
    t = pd.read_parquet(b / "trials.parquet")
    t["S.nu"], t["S.R1"], t["S.C1"] = np.float32(3.0), np.float32(0.5), np.float32(1.99)
    t.to_parquet(b / "trials.parquet")
    syn.write_run(tmp_path / "2", "icub", "sphere", "small", "H", 0, 40, rollout_trials=[])   # no CPG declared
    per_run = bounds.pinned_parameters(analysis.load_runs(tmp_path, quiet=True)).set_index("seed")
    assert len(per_run) == 2
    assert per_run.loc[0, ["source", "pinned"]].tolist() == [bounds.ROLLOUT, pytest.approx(2 / 3)]
    assert per_run.loc[1, ["source", "pinned", "near_high"]].tolist() == [bounds.FINAL_TRIALS, pytest.approx(1 / 3),
                                                                          pytest.approx(1 / 3)]
    share = bounds.pinned_share_table(per_run.reset_index())
    assert len(share) == 1
    row = share.iloc[0]
    assert (row["hand"], row["cpg"], row["n_runs"], row["n_parameters"]) == ("icub", "S", 2, 3)
    assert row["pinned"] == pytest.approx(0.5) and (row["pinned_min"], row["pinned_max"]) == pytest.approx((1 / 3, 2 / 3))
    assert row["source"] == "final trials last rollout"
