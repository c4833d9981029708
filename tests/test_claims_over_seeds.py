"""analysis/claims_over_seeds.py (the paper's claims over seeds, docs/analysis.md "Claims over seeds"): the estimates on
matrices whose answers are known, the bootstrap and the verdicts on units built to hold, fail or straddle, and the
whole table on synthetic run folders whose final rewards per seed are known — a partial grid (a cell with one
finished seed), 3 and 5 seeds."""

from __future__ import annotations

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
from analysis import claims, learning_speed, paper_values  # noqa: E402
from analysis import claims_over_seeds as cos  # noqa: E402
from analysis import claims_over_seeds_markdown as cos_md  # noqa: E402
from cpg_lab.records import final_reward  # noqa: E402


# --- the estimates --------------------------------------------------------------------------

def test_the_estimates_on_known_matrices():
    m = np.array([[3.0, 1.0, 2.0, 5.0],
                  [4.0, 6.0, 1.0, 2.0]])
    assert cos.first_minus_rest(2)(m).tolist() == [3.0 - 5.0, 6.0 - 2.0]
    assert cos.first_minus_rest(1)(m).tolist() == [3.0 - 5.0, 4.0 - 6.0]
    assert cos.lowest_rest_minus_first(m).tolist() == [1.0 - 3.0, 1.0 - 4.0]
    # two CPGs' rates (columns 0, 1) and finals (2, 3): the rate of the CPG with the higher final
    assert cos.best_cpgs_minus(2, 1.0)(m).tolist() == [1.0 - 1.0, 6.0 - 1.0]
    # the first column minus the picked one of the 2 × 2 after it
    m3 = np.array([[7.0, 3.0, 1.0, 2.0, 5.0]])
    assert cos.first_minus_best_cpgs(2)(m3).tolist() == [7.0 - 1.0]
    # spreads: hand A's best per size 4, 2, 2 → (4 − 2) / (8 / 3); hand B's 3, 3, 3 → 0 (two CPGs a size)
    a = [4.0, 1.0, 2.0, 0.0, 1.0, 2.0]
    b = [3.0, 3.0, 3.0, 1.0, 0.0, 3.0]
    assert cos.spread_difference(2)(np.array([a + b]))[0] == pytest.approx(2.0 / (8.0 / 3.0))


# --- one unit: bootstrap, seeds agreeing, verdict ----------------------------------------------

def unit(a, b, seeds_a=(0, 1, 2), seeds_b=(0, 1, 2), paper=None):
    """iCub-like A minus B, on per-seed values."""
    return cos.Unit(1, "A above B", "an object", "A − B", (pd.Series(a, index=list(seeds_a), name="A"),
                                                          pd.Series(b, index=list(seeds_b), name="B")),
                    cos.first_minus_rest(1), paper)


def test_a_unit_paired_by_seed_holds_where_every_seed_agrees():
    row, boot = cos.evaluate(unit([10.0, 20.0, 30.0], [9.0, 19.0, 29.0]))
    assert row["estimate"] == pytest.approx(1.0) and (row["ci_lo"], row["ci_hi"]) == (pytest.approx(1.0), pytest.approx(1.0))
    assert row["verdict"] == cos.HELD and row["seeds_agree"] == 3 and row["n_seeds"] == 3 and row["seeds"] == "0 1 2"
    assert len(boot) == cos.REPLICATES
    # the same values, B's seeds in another order: the pairs differ (−19, +11, +11), and the interval reaches 0
    row, _ = cos.evaluate(unit([10.0, 20.0, 30.0], [29.0, 9.0, 19.0]))
    assert row["estimate"] == pytest.approx(1.0) and row["seeds_agree"] == 2 and row["verdict"] == cos.UNDECIDED
    assert row["detail"] == "per seed 0: -19.0, 1: 11.0, 2: 11.0"


def test_three_seeds_give_the_per_seed_range_and_five_a_narrower_one():
    """With 3 seeds all three drawn alike has chance 1/27 > 2.5% on each side: the 95% interval of a
    difference is its per-seed minimum to maximum. With 5 (1/3125) it lies strictly inside."""
    d3 = np.array([1.0, 4.0, 2.5])
    row, _ = cos.evaluate(unit(list(d3 + 5), [5.0] * 3))
    assert (row["ci_lo"], row["ci_hi"]) == (pytest.approx(d3.min()), pytest.approx(d3.max()))
    d5 = np.array([-1.0, 4.0, 2.5, 3.0, 2.0])
    row, _ = cos.evaluate(unit(list(d5 + 5), [5.0] * 5, range(5), range(5)))
    assert d5.min() < row["ci_lo"] < d5.mean() < row["ci_hi"] < d5.max()
    assert row["estimate"] == pytest.approx(d5.mean()) and row["seeds_agree"] == 4 and row["n_seeds"] == 5
    row, _ = cos.evaluate(unit([1.0, 2.0, 1.5, 0.5, 1.0], [5.0] * 5, range(5), range(5)))
    assert row["ci_hi"] < 0 and row["verdict"] == cos.NOT_HELD and row["seeds_agree"] == 0


def test_a_unit_reads_the_seeds_both_cells_have_and_too_few_is_said():
    row, _ = cos.evaluate(unit([3.0, 4.0, 5.0, 6.0, 7.0], [1.0, 1.0, 1.0], range(5), (2, 3, 4)))
    assert row["n_seeds"] == 3 and row["seeds"] == "2 3 4" and row["estimate"] == pytest.approx(5.0)
    row, boot = cos.evaluate(unit([3.0, 4.0], [1.0], (0, 1), (1,)))
    assert boot is None and row["verdict"] == cos.TOO_FEW and row["n_seeds"] == 1 and np.isnan(row["estimate"])
    assert row["detail"] == "seeds: B 1"
    row, _ = cos.evaluate(unit([3.0, 4.0], [1.0, 2.0], (0, 1), (2, 3)))
    assert row["verdict"] == cos.TOO_FEW and row["detail"] == "seeds: none in common"


def test_the_paper_column_is_the_same_estimate_on_the_papers_values():
    row, _ = cos.evaluate(unit([3.0, 4.0, 5.0], [1.0, 1.0, 1.0], paper=(4.5, 1.2)))
    assert row["paper"] == pytest.approx(3.3)
    assert np.isnan(cos.evaluate(unit([3.0, 4.0, 5.0], [1.0, 1.0, 1.0]))[0]["paper"])


def test_the_draws_are_fixed_and_shared_by_units_with_the_same_seeds():
    a = cos.seed_draws((0, 1, 2))
    assert a is cos.seed_draws((0, 1, 2)) and a.shape == (cos.REPLICATES, 3) and set(np.unique(a)) == {0, 1, 2}
    assert not np.array_equal(a, cos.seed_draws((2, 3, 4)))


def test_a_checks_verdict_is_its_counts_interval_against_the_bar():
    assert cos.check_verdict(3, 3, 3) == cos.HELD
    assert cos.check_verdict(2, 3, 3) == cos.UNDECIDED
    assert cos.check_verdict(1, 2, 3) == cos.NOT_HELD
    units = pd.DataFrame([
        {"claim": 1, "check": "c", "comparison": "x", "estimate": 2.0, "verdict": cos.HELD, "paper": 1.0},
        {"claim": 1, "check": "c", "comparison": "x", "estimate": 1.0, "verdict": cos.UNDECIDED, "paper": -1.0},
        {"claim": 1, "check": "c", "comparison": "x", "estimate": np.nan, "verdict": cos.TOO_FEW, "paper": 1.0},
        {"claim": 4, "check": "d", "comparison": "y", "estimate": 1.0, "verdict": cos.HELD, "paper": np.nan},
        {"claim": 4, "check": "d", "comparison": "y", "estimate": -1.0, "verdict": cos.NOT_HELD, "paper": np.nan}])
    one = np.ones(cos.REPLICATES)
    boots = [one, np.r_[one[:100] * -1, one[100:]], None, one, -one]
    c = cos.check_rows(units, boots).set_index("check")
    # c: 2 of 2 evaluable above 0; in 100 of 2000 replicates only 1 (5% > 2.5%); the paper's count there is 1
    assert c.loc["c", ["units", "too_few", "held", "undecided", "count", "count_lo", "count_hi", "bar"]].tolist() == \
        [3, 1, 1, 1, 2.0, 1.0, 2.0, 1.0]
    assert c.loc["c", "bar_from"] == "paper" and c.loc["c", "verdict"] == cos.HELD
    # d: no paper value, so every unit is the bar: 1 of 2
    assert c.loc["d", ["count", "bar", "bar_from", "verdict"]].tolist() == [1.0, 2.0, "all units", cos.NOT_HELD]


# --- the table on synthetic runs ---------------------------------------------------------------

N = 200
TAU = {"S": 20.0, "C": 40.0, "H": 5.0}     # CPG-H rises fastest
FINAL = {("icub", "S"): 1.0, ("icub", "C"): 10.0, ("icub", "H"): 12.0,
         ("dlr", "S"): 0.5, ("dlr", "C"): 4.0, ("dlr", "H"): 3.0}
OBJECTS = (("sphere", "small"), ("cube", "small"), ("cylinder", "small"))


def target(hand, shape, cpg, seed) -> float:
    """The known final level: the DLR's CPG-C on the small sphere reaches 20 at seed 2 (above the iCub's
    best); everything a little higher for higher seeds."""
    if (hand, shape, cpg, seed) == ("dlr", "sphere", "C", 2):
        return 20.0
    return FINAL[(hand, cpg)] + 0.1 * seed


def rewards(hand, shape, cpg, seed) -> np.ndarray:
    return target(hand, shape, cpg, seed) * (1 - np.exp(-np.arange(N) / TAU[cpg]))


def write_grid(root, seeds, unfinished=(), scale=None, **kw):
    """Both hands × OBJECTS × S, C, H × ``seeds``; ``unfinished``: (hand, shape, cpg, seed) left without
    result.json. CPG-H's gates constant per seed: seeds 0 and 2 alike, seed 1 apart. ``scale``: {hand: k}
    multiplies that hand's rewards; ``kw`` goes to every run (synthetic_runs.write_run)."""
    job = 0
    for hand in ("icub", "dlr"):
        for shape, size in OBJECTS:
            for cpg in TAU:
                for seed in seeds:
                    d = syn.write_run(root / str(job), hand, shape, size, cpg, seed, N, rollout_trials=[],
                                      rewards=rewards(hand, shape, cpg, seed) * (scale or {}).get(hand, 1.0),
                                      finished=(hand, shape, cpg, seed) not in unfinished, **kw)
                    if cpg == "H":
                        t = pd.read_parquet(d / "trials.parquet")
                        for j, g in zip("SMC", [(0.1, 0.1, 0.8), (0.1, 0.7, 0.2)][seed % 2]):
                            t[f"gate.{j}"] = np.float32(g)
                        t.to_parquet(d / "trials.parquet")
                    job += 1
    return root


def known_final(hand, shape, cpg, seed) -> float:
    return final_reward(rewards(hand, shape, cpg, seed))


@pytest.fixture(scope="module")
def three_seeds(tmp_path_factory):
    unfinished = {("icub", "cylinder", "S", 1), ("icub", "cylinder", "S", 2), *(("dlr", "cylinder", "H", s) for s in range(3))}
    root = write_grid(tmp_path_factory.mktemp("cos") / "grid", (0, 1, 2), unfinished)
    runs = analysis.load_runs(root, quiet=True)
    return runs, cos.claims_over_seeds(runs, learning_speed.speed_tables(runs, 1), None, window=1)


def test_the_comparisons_on_a_partial_three_seed_grid(three_seeds):
    _runs, c = three_seeds
    u = c.units.set_index(["check", "unit"])
    best = claims.ICUB_ABOVE_DLR_BEST
    cube = u.loc[(best, "small cube")]
    expected = np.mean([known_final("icub", "cube", "H", s) - known_final("dlr", "cube", "C", s) for s in range(3)])
    assert cube["estimate"] == pytest.approx(expected, rel=1e-5)
    assert (cube["verdict"], cube["seeds_agree"], cube["n_seeds"]) == (cos.HELD, 3, 3)
    p = {(r.hand, r.size, r.shape, r.cpg): r.final_reward for r in paper_values.final_rewards().itertuples()}
    paper = max(p[("icub", "small", "cube", c)] for c in TAU) - max(p[("dlr", "small", "cube", c)] for c in TAU)
    assert cube["paper"] == pytest.approx(paper)
    sphere = u.loc[(best, "small sphere")]      # the DLR's seed 2 beats the iCub: two seeds of three agree
    assert (sphere["verdict"], sphere["seeds_agree"]) == (cos.UNDECIDED, 2)
    assert sphere["ci_lo"] == pytest.approx(known_final("icub", "sphere", "H", 2) - known_final("dlr", "sphere", "C", 2),
                                            rel=1e-5)
    # the iCub's CPG-S on the small cylinder has one finished seed: every unit reading it says so
    cyl = u.loc[(best, "small cylinder")]
    assert cyl["verdict"] == cos.TOO_FEW and cyl["n_seeds"] == 0
    assert cyl["detail"] == "seeds: iCub CPG-S small cylinder 1, DLR/HIT II CPG-H small cylinder 0"
    assert u.loc[(claims.s_worst_check("icub"), "small cylinder"), "verdict"] == cos.TOO_FEW
    assert u.loc[(claims.s_worst_check("dlr"), "small cube"), "verdict"] == cos.HELD
    per_cpg = u.loc[(claims.ICUB_ABOVE_DLR_PER_CPG, "CPG-C small sphere")]
    assert per_cpg["seeds_agree"] == 2 and per_cpg["verdict"] == cos.UNDECIDED
    # claim 4: CPG-H rises 8× faster than C, the best single CPG: the best single's trials to the level
    # minus H's, per seed, from the known curves (window 1: the first trial done at or above the level)
    faster = u.loc[(claims.h_faster_check("icub"), "small cube")]
    finals = {c: np.mean([known_final("icub", "cube", c, s) for s in range(3)]) for c in ("C", "H")}
    level = learning_speed.HALF * min(finals.values())

    def trials_to(c, s):
        return float(np.argmax(rewards("icub", "cube", c, s) >= level) + 1)
    assert faster["estimate"] == pytest.approx(np.mean([trials_to("C", s) - trials_to("H", s) for s in range(3)]))
    assert faster["verdict"] == cos.HELD
    # the best single CPG and the level are the object's own: in the unit's detail, while every unit of
    # the check (and the check's row) states the one comparison they share
    assert faster["detail"].startswith(f"best single CPG-C, common level {level:.3g}; per seed 0: ")
    assert set(c.units.loc[c.units["check"] == claims.h_faster_check("icub"), "comparison"]) == {cos.H_FASTER_COMPARISON}
    assert c.checks.set_index("check").loc[claims.h_faster_check("icub"), "comparison"] == cos.H_FASTER_COMPARISON
    # over the first 20%, H (τ 5) earns ~0.87 of its final, C (τ 40) ~0.37: more for H but where the DLR's C
    # reaches 20 (the small sphere's seed 2)
    assert u.loc[(claims.h_earlier_check("dlr"), "small cube"), "verdict"] == cos.HELD
    earlier = u.loc[(claims.h_earlier_check("dlr"), "small sphere")]
    assert (earlier["verdict"], earlier["seeds_agree"]) == (cos.UNDECIDED, 2)
    learns = u.loc[(claims.learns_check("dlr"), "CPG-S small cube")]
    assert learns["verdict"] == cos.HELD and learns["seeds_agree"] == 3
    # the DLR's CPG-H on the small cylinder has no finished run: its units are there, with no seeds
    for check, name in ((claims.learns_check("dlr"), "CPG-H small cylinder"), (claims.h_faster_check("dlr"), "small cylinder"),
                        (claims.h_earlier_check("dlr"), "small cylinder"), (cos.mixtures_check("dlr"), "small cylinder")):
        assert (u.loc[(check, name), "verdict"], u.loc[(check, name), "n_seeds"]) == (cos.TOO_FEW, 0)
    assert u.loc[(claims.learns_check("dlr"), "CPG-H small cylinder"), "detail"] == \
        "seeds: DLR/HIT II CPG-H small cylinder 0, DLR/HIT II CPG-H small cylinder first 20% 0"


def test_the_gate_mixtures_count_pairs_of_seeds(three_seeds):
    """Seeds 0 and 2 on one mixture, 1 on another (L1 1.2); finals 12.0 / 12.1 / 12.2 on the iCub: pairs
    0–1 and 1–2 differ in mixture within 10% of reward. The DLR's small sphere H likewise."""
    _runs, c = three_seeds
    u = c.units.set_index(["check", "unit"])
    m = u.loc[(cos.mixtures_check("icub"), "small cube")]
    assert (m["verdict"], m["estimate"], m["detail"]) == (cos.HELD, 2.0, "2 of 3 pairs: 0–1, 1–2")
    assert np.isnan(m["ci_lo"])


def test_the_claims_table_counts_the_units(three_seeds):
    _runs, c = three_seeds
    t = c.checks.set_index("check")
    best = t.loc[claims.ICUB_ABOVE_DLR_BEST]
    assert best[["units", "too_few", "held", "undecided", "not_held"]].tolist() == [3, 1, 1, 1, 0]
    # both evaluable estimates > 0; replicates that draw seed 2 twice for the sphere count 1
    assert best[["count", "count_lo", "count_hi", "bar", "bar_from"]].tolist() == [2.0, 1.0, 2.0, 2.0, "paper"]
    assert best["verdict"] == cos.UNDECIDED
    learns = t.loc[claims.learns_check("icub")]
    assert learns["bar_from"] == "all units" and learns["units"] == 9 and learns["too_few"] == 1
    assert set(t["claim"]) == {1, 3, 4}        # one size per shape: claim 2 is not asked
    md = cos_md.to_markdown(c, "Left out: nothing really.")
    assert md.startswith("| # | check | verdict |") and md.rstrip().endswith("Left out: nothing really.")
    assert f"| 1 | {claims.ICUB_ABOVE_DLR_BEST} | **undecided** | 2 [1, 2] of 2 | 2 (paper) | 1 / 0 / 1 / 1 |" in md


def test_five_seeds(tmp_path):
    root = write_grid(tmp_path / "grid", range(5))
    runs = analysis.load_runs(root, quiet=True)
    c = cos.claims_over_seeds(runs, learning_speed.speed_tables(runs, 1), None, window=1)
    cube = c.units.set_index(["check", "unit"]).loc[(claims.ICUB_ABOVE_DLR_BEST, "small cube")]
    assert (cube["n_seeds"], cube["seeds"], cube["seeds_agree"], cube["verdict"]) == (5, "0 1 2 3 4", 5, cos.HELD)
    m = c.units.set_index(["check", "unit"]).loc[(cos.mixtures_check("icub"), "small cube")]
    assert m["detail"].startswith("6 of 10 pairs")     # seeds 0, 2, 4 against 1, 3


def test_two_engines_are_counted_apart_and_side_by_side(tmp_path):
    """The same grid on PyBullet and, with the iCub's rewards a tenth, on MuJoCo: each engine's checks
    are its own (iCub above DLR holds on PyBullet, not on MuJoCo), and the Markdown opens with them side
    by side."""
    write_grid(tmp_path / "pybullet", range(3))
    write_grid(tmp_path / "mujoco", range(3), scale={"icub": 0.1}, physics_cfg={"engine": "mujoco"})
    runs = analysis.load_runs(tmp_path, quiet=True)
    c = cos.claims_over_seeds(runs, learning_speed.speed_tables(runs, 1), None, window=1)
    best = c.checks[c.checks["check"] == claims.ICUB_ABOVE_DLR_BEST].set_index("engine")
    assert best.loc["pybullet", "verdict"] == cos.UNDECIDED      # the small sphere: the DLR wins at seed 2
    assert best.loc["mujoco", "verdict"] == cos.NOT_HELD and best.loc["mujoco", "count"] == 0
    md = cos_md.to_markdown(c)
    assert md.startswith("### The checks at each level of engine\n\n| # | check | pybullet | mujoco |")
    row = next(ln for ln in md.splitlines() if ln.startswith(f"| 1 | {claims.ICUB_ABOVE_DLR_BEST} |"))
    assert row.endswith("| **undecided** 3 [2, 3] of 3 | **not held** 0 [0, 0] of 3 |")
    assert md.count("\n### ") == 2                                # then each engine's own table


@pytest.mark.slow
def test_draw_all_writes_the_claims_over_seeds(three_seeds, tmp_path):
    runs, c = three_seeds
    done = analysis.draw_all(runs, tmp_path, window=1, details=False, quiet=True)
    assert {"claims_over_seeds", "claim_comparisons"} <= set(done)
    checks = pd.read_csv(tmp_path / "claims_over_seeds.csv")
    units = pd.read_csv(tmp_path / "claim_comparisons.csv")
    assert len(checks) == len(c.checks) and len(units) == len(c.units)
    assert list(units.columns) == cos.UNIT_COLUMNS and list(checks.columns) == cos.CHECK_COLUMNS
    assert (tmp_path / "claims_over_seeds.md").read_text() == cos_md.to_markdown(c)
