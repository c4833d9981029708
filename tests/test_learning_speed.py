"""analysis/learning_speed.py (the paper's claim 4, docs/reproduction.md): learning speed and CPG-H's gate mixtures, on
synthetic run folders whose curves and gates are known, and on a downsampled copy of them."""

from __future__ import annotations

import math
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

import analysis  # noqa: E402
from analysis import learning_speed as ls  # noqa: E402
from analysis.downsample import downsample_runs  # noqa: E402

N = 200
# (final, tau) of reward(t) = final · (1 − exp(−t / tau)) per object × CPG: on the small sphere H
# rises fastest (tau 10) although C ends higher; on the large cube H is the slowest.
CURVES = {
    ("sphere", "small"): {"S": (2.0, 30.0), "M": (6.0, 40.0), "C": (12.0, 60.0), "H": (10.0, 10.0)},
    ("cube", "large"): {"S": (1.0, 30.0), "M": (5.0, 20.0), "C": (8.0, 15.0), "H": (9.0, 80.0)},
}
# final gates (S, M, C) of the two CPG-H seeds: different mixtures
GATES = {0: (0.1, 0.1, 0.8), 1: (0.1, 0.7, 0.2)}


def curve(final, tau, seed):
    """The known curve, a little higher for seed 1 (so the seeds' final rewards differ)."""
    return (final * (1 + 0.05 * seed)) * (1 - np.exp(-np.arange(N) / tau))


@pytest.fixture(scope="module")
def speed_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("speed") / "sweep"
    job = 0
    for (shape, size), cpgs in CURVES.items():
        for cpg, (final, tau) in cpgs.items():
            for seed in (0, 1):
                d = syn.write_run(root / str(job), "icub", shape, size, cpg, seed, N, rollout_trials=[],
                                  rewards=curve(final, tau, seed))
                if cpg == "H":   # overwrite the made-up gates: constant, known mixtures
                    t = pd.read_parquet(d / "trials.parquet")
                    for j, v in zip("SMC", GATES[seed]):
                        t[f"gate.{j}"] = np.float32(v)
                    t.to_parquet(d / "trials.parquet")
                job += 1
    return root


@pytest.fixture(scope="module")
def speed_runs(speed_dir):
    return analysis.load_runs(speed_dir, quiet=True)


def first_reach(r, level):
    """Trials done (index + 1) when r first reaches level — by a plain loop."""
    for i, x in enumerate(r):
        if x >= level:
            return i + 1
    return math.nan


def test_trials_to_level_and_early_reward_are_the_definitions():
    r = np.linspace(0.0, 10.0, 101)
    assert ls.trials_to_level(np.arange(1, 102), r, 5.0) == 51
    assert math.isnan(ls.trials_to_level(np.arange(1, 102), r, 11.0))     # never reached
    assert ls.trials_to_level(np.arange(1, 102), r, 0.0) == 1              # nothing to reach
    assert ls.early_reward(np.arange(100.0)) == pytest.approx(np.mean(np.arange(20.0)))
    assert ls.early_reward(np.arange(100.0), 0.5) == pytest.approx(np.mean(np.arange(50.0)))
    # rows that stand for several trials (downsampled): row means weighted by their trials
    assert ls.early_reward(np.array([1.0, 3.0, 100.0]), 0.2, trials_in_row=[5, 5, 40]) == pytest.approx(2.0)


def test_speed_summary_h_against_the_best_single_cpg(speed_runs):
    per_run = ls.run_speed_table(speed_runs, window=1)
    assert len(per_run) == 16 and per_run["cpg"].iloc[:4].tolist() == ["S", "S", "M", "M"]
    s = ls.speed_summary(speed_runs, per_run, window=1)
    for (shape, size), cpgs in CURVES.items():
        obj = f"{shape}_{size}"
        o = s[s["object"] == obj].set_index("cpg")
        finals = {c: np.mean([analysis.final_reward(curve(*cpgs[c], k)) for k in (0, 1)]) for c in cpgs}
        best = max("SMC", key=finals.get)
        level = 0.5 * min(finals["H"], finals[best])
        h = o.loc["H"]
        assert h["best_single"] == best and h["common_level"] == pytest.approx(level)
        for col, c in (("h_trials_to_common", "H"), ("best_trials_to_common", best)):
            assert h[col] == pytest.approx(np.mean([first_reach(curve(*cpgs[c], k), level) for k in (0, 1)]))
        for c in cpgs:
            own = np.mean([first_reach(curve(*cpgs[c], k), 0.5 * analysis.final_reward(curve(*cpgs[c], k)))
                           for k in (0, 1)])
            assert o.loc[c, "trials_to_half"] == pytest.approx(own)
            early = np.mean([np.mean(curve(*cpgs[c], k)[:40]) for k in (0, 1)])
            assert o.loc[c, "early_reward"] == pytest.approx(early, rel=1e-6)
        assert math.isnan(o.loc["C", "h_faster"])                         # verdicts on the H row only
    sphere = s[(s["object"] == "sphere_small") & (s["cpg"] == "H")].iloc[0]
    cube = s[(s["object"] == "cube_large") & (s["cpg"] == "H")].iloc[0]
    assert (sphere["h_faster"], sphere["h_earlier"]) == (1.0, 1.0)
    assert (cube["h_faster"], cube["h_earlier"]) == (0.0, 0.0)
    md = ls.to_markdown(s, ls.gate_mixtures(per_run), window=1)
    assert "before the best single CPG on 1 of 2 objects" in md
    assert "first 20% of trials on 1 of 2" in md


def test_gate_mixtures_of_two_seeds(speed_runs):
    m = ls.gate_mixtures(ls.run_speed_table(speed_runs, window=1))
    assert set(m["object"]) == {"sphere_small", "cube_large"} and (m["n"] == 2).all()
    row = m[m["object"] == "sphere_small"].iloc[0]
    want = sum(abs(a - b) for a, b in zip(GATES[0], GATES[1]))
    assert row["max_gate_distance"] == pytest.approx(want, abs=1e-6) and row["pair"] == "0–1"
    assert row["gates"] == "S0.10 M0.10 C0.80 | S0.10 M0.70 C0.20"
    fr = [analysis.final_reward(curve(*CURVES[("sphere", "small")]["H"], k)) for k in (0, 1)]
    assert row["reward_cv"] == pytest.approx(np.std(fr, ddof=1) / np.mean(fr), rel=1e-5)
    assert row["reward_spread"] == pytest.approx((max(fr) - min(fr)) / max(fr), rel=1e-5)


def test_downsampled_copies_give_the_same_speeds(speed_dir, tmp_path):
    """Committed reference runs are downsampled (rows of `every` trials): the speeds from them match
    the full runs' to within a row."""
    downsample_runs([speed_dir], tmp_path / "small", every=20)
    full = ls.run_speed_table(analysis.load_runs(speed_dir, quiet=True), window=40).set_index(
        ["object", "cpg", "seed"]).sort_index()
    small = ls.run_speed_table(analysis.load_runs(tmp_path / "small", quiet=True), window=40).set_index(
        ["object", "cpg", "seed"]).sort_index()
    assert len(full) == len(small) == 16
    assert np.allclose(small["early_reward"], full["early_reward"], rtol=1e-5)   # 40 trials = 2 rows
    assert (np.abs(small["trials_to_half"] - full["trials_to_half"]) <= 20).all()
    assert np.allclose(small["gate.M"], full["gate.M"], atol=1e-6, equal_nan=True)
    assert small["gate.M"].notna().sum() == 4


def test_draw_all_writes_the_learning_speed_tables(speed_runs, tmp_path):
    done = analysis.draw_all(speed_runs, tmp_path / "figs", window=1, details=False, quiet=True)
    assert {"learning_speed", "gate_mixtures"} <= set(done)
    md = (tmp_path / "figs" / "learning_speed.md").read_text()
    assert md.startswith("### iCub") and "CPG-H gate mixtures across seeds" in md
    csv = pd.read_csv(tmp_path / "figs" / "learning_speed.csv")
    assert len(csv) == 8 and {"trials_to_half", "early_reward", "h_faster"} <= set(csv.columns)
    assert len(pd.read_csv(tmp_path / "figs" / "gate_mixtures.csv")) == 2


def test_a_seed_that_never_reaches_the_level_counts_as_its_run_length(tmp_path):
    c = curve(8.0, 20.0, 0)
    h0, h1 = curve(10.0, 5.0, 0), np.zeros(N)          # H's seed 1 never learns
    for job, (cpg, seed, r) in enumerate([("C", 0, c), ("C", 1, c), ("H", 0, h0), ("H", 1, h1)]):
        syn.write_run(tmp_path / str(job), "dlr", "cylinder", "medium", cpg, seed, N, rollout_trials=[],
                      rewards=r)
    runs = analysis.load_runs(tmp_path, quiet=True)
    s = ls.speed_summary(runs, ls.run_speed_table(runs, window=1), window=1)
    h = s[s["cpg"] == "H"].iloc[0]
    level = 0.5 * min(np.mean([analysis.final_reward(h0), 0.0]), analysis.final_reward(c))
    assert h["common_level"] == pytest.approx(level)
    assert h["h_trials_to_common"] == pytest.approx((first_reach(h0, level) + N) / 2)
    assert h["best_trials_to_common"] == pytest.approx(first_reach(c, level))
    assert h["h_faster"] == 0.0          # H's seed 0 is faster than C, but the mean with a censored seed is not


def test_fall_is_a_peak_then_a_final_below_a_tenth_of_it():
    done = np.arange(1, 101, dtype=float)
    rise_then_zero = np.r_[np.linspace(0, 20, 50), np.linspace(20, 0, 10), np.zeros(40)]
    peak, fell_at = ls.fall(done, rise_then_zero, final=0.0)
    assert peak == 20.0
    assert fell_at == 60.0          # the descent 20 → 0 in 10 rows first drops below 2 on row 60
    relapse = np.r_[np.linspace(0, 20, 50), np.zeros(10), np.full(10, 15.0), np.zeros(30)]
    assert ls.fall(done, relapse, final=0.0) == (20.0, 71.0)   # from row 71 on it stays down
    dip_and_back = np.r_[np.linspace(0, 20, 50), np.zeros(10), np.full(40, 19.0)]
    assert np.isnan(ls.fall(done, dip_and_back, final=19.0)[1])     # it ended high: did not fall
    assert np.isnan(ls.fall(done, np.linspace(0, 5, 100), final=5.0)[1])
    assert np.isnan(ls.fall(done, np.zeros(100), final=0.0)[1])     # never learned: nothing to fall from


def test_a_run_that_learned_and_lost_it_is_listed_as_fallen(tmp_path):
    up = curve(8.0, 20.0, 0)
    lost = np.where(np.arange(N) < 120, curve(8.0, 20.0, 1), 0.0)   # seed 1 stops earning at trial 120
    for job, (seed, r) in enumerate([(0, up), (1, lost)]):
        syn.write_run(tmp_path / "sweep" / str(job), "icub", "cube", "small", "C", seed, N,
                      rollout_trials=[], rewards=r)
    runs = analysis.load_runs(tmp_path / "sweep", quiet=True)
    done = analysis.draw_all(runs, tmp_path / "figs", window=10, details=False, quiet=True)
    fallen = pd.read_csv(tmp_path / "figs" / "fallen_runs.csv")
    assert fallen["seed"].tolist() == [1] and done["fallen_runs"]["data"]["seed"].tolist() == [1]
    assert fallen["final_reward"].iloc[0] == 0.0
    assert fallen["peak_reward"].iloc[0] == pytest.approx(lost[110:120].mean())   # the last full window
    assert 120 < fallen["fell_at"].iloc[0] <= 130          # stays below a tenth within one window of 120
    md = (tmp_path / "figs" / "learning_speed.md").read_text()
    assert "1 of 2 finished runs ended below 10%" in md
