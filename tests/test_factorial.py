"""analysis/factorial.py: the size × thumb-opposition 2 × 2 on synthetic run folders with known
effects, and on a small real sweep of +experiment=opposition_vs_size."""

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
from analysis import factorial as fx  # noqa: E402
from analysis.figures.factorial import plot_interaction  # noqa: E402
from analysis.statistics import t_quantile  # noqa: E402
from analysis.figures.common import plt  # noqa: E402

N_TRIALS = 40
SIGMA = 0.2
OFFSETS = SIGMA * np.array([-1.0, 0.0, 1.0])   # per cell: sample mean exactly 0, sample std SIGMA
SCALES = (1.0, 1.62)
OPPS = ("active", "fixed")
# per block (object, CPG): base, size main effect, interaction; opposition main effect is 0
BLOCKS = {
    (("sphere", "small"), "C"): (4.0, -1.2, 0.8),
    (("sphere", "small"), "H"): (4.4, -1.0, 0.6),
    (("cube", "large"), "C"): (3.0, -0.6, 0.4),
    (("cube", "large"), "H"): (3.2, -0.8, 1.0),
}
T975 = {2: 4.302653, 8: 2.306004, 32: 2.036933}   # Student t 97.5% quantiles


def truth(base, size_eff, inter, scale, opp):
    """Cell means with the given size main effect, interaction, and no opposition main effect."""
    a = 0.5 if scale == SCALES[1] else -0.5
    b = 0.5 if opp == OPPS[1] else -0.5
    return base + size_eff * a + inter * (a * b)


def write_factorial_run(path, shape, size, cpg, seed, scale, opp, final, finished=True):
    syn.write_run(path, "icub", shape, size, cpg, seed, N_TRIALS, rollout_trials=[],
                  finished=finished, hand_cfg={"scale": scale, "thumb": {"opposition": opp}},
                  extra_overrides=[f"hand.scale={scale}", f"hand.thumb.opposition={opp}"])
    t = pd.read_parquet(path / "trials.parquet")
    k = math.ceil(0.05 * N_TRIALS)                    # the final reward's window: last 5%
    t.loc[t.index[-k:], "reward"] = np.float32(final)
    t.to_parquet(path / "trials.parquet", index=False)


@pytest.fixture(scope="session")
def fact_dir(tmp_path_factory):
    """2 objects × 2 CPGs × 2 scales × 2 oppositions × 3 seeds (Hydra-like numbered jobs), plus one
    unfinished 4th seed with an absurd reward in one cell."""
    root = tmp_path_factory.mktemp("fact") / "opposition_vs_size"
    job = 0
    for ((shape, size), cpg), (base, s_eff, inter) in BLOCKS.items():
        for scale in SCALES:
            for opp in OPPS:
                mu = truth(base, s_eff, inter, scale, opp)
                for seed, off in enumerate(OFFSETS):
                    write_factorial_run(root / str(job), shape, size, cpg, seed, scale, opp, mu + off)
                    job += 1
    write_factorial_run(root / str(job), "sphere", "small", "C", 3, 1.62, "fixed", 100.0,
                        finished=False)
    return root


@pytest.fixture(scope="session")
def fact_runs(fact_dir):
    return analysis.load_runs(fact_dir, quiet=True)


@pytest.fixture(scope="session")
def table(fact_runs):
    return fx.factorial_table(fact_runs)


def _row(t, obj, cpg, effect):
    e = t[(t["object"] == obj) & (t["cpg"] == cpg) & (t["effect"] == effect)]
    assert len(e) == 1, (obj, cpg, effect)
    return e.iloc[0]


# --- loading ----------------------------------------------------------------------------------

def test_loader_has_scale_and_opposition_from_the_config(fact_runs, tmp_path):
    r = fact_runs.runs
    assert {"hand_scale", "opposition"} <= set(r.columns)
    assert set(r["hand_scale"]) == set(SCALES) and set(r["opposition"]) == set(OPPS)
    assert (r["hand_scale"].astype(str) == r["override.hand.scale"]).all()
    assert (r["opposition"] == r["override.hand.thumb.opposition"]).all()
    # not overridden: from the config all the same (iCub active, DLR fixed, both scale 1)
    syn.write_sweep(tmp_path / "plain", hands=("icub", "dlr"), shapes=("sphere",), sizes=("small",),
                    cpgs=("H",), seeds=(0,), n_trials=N_TRIALS, rollout_trials=[])
    p = analysis.load_runs(tmp_path / "plain", quiet=True).runs.set_index("hand")
    assert "override.hand.scale" not in p.columns
    assert p.loc["icub", "opposition"] == "active" and p.loc["dlr", "opposition"] == "fixed"
    assert p["hand_scale"].tolist() == [1.0, 1.0]
    # a config without hand.scale / thumb: the schema's defaults
    d = tmp_path / "bare"
    syn.write_run(d, n_trials=N_TRIALS, rollout_trials=[])
    (d / ".hydra" / "config.yaml").write_text("hand: {name: icub}\nobject: {name: sphere_small}\n")
    b = analysis.load_runs(d, quiet=True).runs.iloc[0]
    assert b["hand_scale"] == 1.0 and b["opposition"] == "active"


# --- statistics -------------------------------------------------------------------------------

def test_t_quantile_known_values():
    for df, q in {1: 12.706205, 2: 4.302653, 5: 2.570582, 8: 2.306004, 30: 2.042272}.items():
        assert t_quantile(0.975, df) == pytest.approx(q, rel=1e-5)
    assert t_quantile(0.975, 1e9) == pytest.approx(1.959964, rel=1e-5)
    assert t_quantile(0.95, 10) == pytest.approx(1.812461, rel=1e-5)
    assert math.isnan(t_quantile(0.975, 0)) and math.isnan(t_quantile(0.975, float("nan")))   # no interval


def test_cells_mean_std_ci_and_unfinished_excluded(table):
    cells = table[table["kind"] == "cell"]
    assert len(cells) == (len(BLOCKS) + 1) * 4            # + the pooled block
    half = T975[2] * SIGMA / math.sqrt(3)
    for ((shape, size), cpg), (base, s_eff, inter) in BLOCKS.items():
        for scale in SCALES:
            for opp in OPPS:
                e = _row(table, f"{shape}_{size}", cpg, f"hand_scale={scale}, opposition={opp}")
                mu = truth(base, s_eff, inter, scale, opp)
                assert e["n"] == 3 and e["seeds"] == "0 1 2" and e["df"] == pytest.approx(2)
                assert e["mean"] == pytest.approx(mu, abs=1e-5)
                assert e["std"] == pytest.approx(SIGMA, rel=1e-4)
                assert e["ci_lo"] == pytest.approx(mu - half, abs=1e-4)
                assert e["ci_hi"] == pytest.approx(mu + half, abs=1e-4)
                assert e["n_unfinished"] == int((shape, cpg, scale, opp) == ("sphere", "C", 1.62, "fixed"))


def test_effects_recover_the_truth_with_welch_cis(table):
    eff = table[table["kind"] == "effect"]
    assert set(eff["effect"]) == {"hand_scale", "opposition", "hand_scale:opposition"}
    main_half = T975[8] * SIGMA / math.sqrt(3)            # 4 cells × (±1/2)² σ²/3, df 8
    inter_half = T975[8] * 2 * SIGMA / math.sqrt(3)       # 4 cells × (±1)² σ²/3, df 8
    for ((shape, size), cpg), (_base, s_eff, inter) in BLOCKS.items():
        obj = f"{shape}_{size}"
        for effect, true, half in (("hand_scale", s_eff, main_half), ("opposition", 0.0, main_half),
                                   ("hand_scale:opposition", inter, inter_half)):
            e = _row(table, obj, cpg, effect)
            assert e["mean"] == pytest.approx(true, abs=1e-5), (obj, cpg, effect)
            assert e["ci_lo"] < true < e["ci_hi"]
            assert e["df"] == pytest.approx(8)
            assert (e["ci_hi"] - e["ci_lo"]) / 2 == pytest.approx(half, rel=1e-4)
            assert e["n"] == 12
        # the size effect and the interaction are found (CI excludes 0), opposition's is not
        assert not (_row(table, obj, cpg, "hand_scale")["ci_lo"] < 0 < _row(table, obj, cpg, "hand_scale")["ci_hi"])
        assert _row(table, obj, cpg, "opposition")["ci_lo"] < 0 < _row(table, obj, cpg, "opposition")["ci_hi"]
    assert "DLR size − iCub size" in _row(table, "sphere_small", "C", "hand_scale")["contrast"]
    assert "opposition fixed − opposition active" in _row(table, "sphere_small", "C", "opposition")["contrast"]


def test_pooled_rows_average_over_objects_and_cpgs(table):
    truths = np.array(list(BLOCKS.values()))
    for effect, true in (("hand_scale", truths[:, 1].mean()), ("opposition", 0.0),
                         ("hand_scale:opposition", truths[:, 2].mean())):
        e = _row(table, "all", "all", effect)
        assert e["n_blocks"] == 4 and e["n"] == 48
        assert e["mean"] == pytest.approx(true, abs=1e-5)
        assert e["df"] == pytest.approx(32)                   # 16 cells × 2 df, equal variances
        assert e["ci_lo"] < true < e["ci_hi"]
    e = _row(table, "all", "all", "hand_scale:opposition")
    assert (e["ci_hi"] - e["ci_lo"]) / 2 == pytest.approx(T975[32] * SIGMA / math.sqrt(3), rel=1e-4)
    c = _row(table, "all", "all", "hand_scale=1.0, opposition=active")
    assert c["mean"] == pytest.approx(np.mean([truth(*v, 1.0, "active") for v in BLOCKS.values()]))


@pytest.mark.slow
def test_welch_interaction_ci_covers_at_95_percent():
    """Unequal variances and n: the interaction's Welch CI covers the truth ~95% of the time."""
    rng = np.random.default_rng(7)
    sds = {(1.0, "active"): 0.1, (1.0, "fixed"): 0.4, (1.62, "active"): 0.25, (1.62, "fixed"): 0.6}
    ns = {(1.0, "active"): 3, (1.0, "fixed"): 5, (1.62, "active"): 4, (1.62, "fixed"): 3}
    hits, reps = 0, 150
    for _ in range(reps):
        rows = [{"hand": "icub", "object": "o", "cpg": "H", "hand_scale": a, "opposition": b,
                 "finished": True, "seed": i,
                 "final_reward": truth(2.0, -0.5, 0.7, a, b) + sds[(a, b)] * rng.standard_normal()}
                for (a, b) in sds for i in range(ns[(a, b)])]
        e = _row(fx.factorial_table(pd.DataFrame(rows)), "o", "H", "hand_scale:opposition")
        hits += e["ci_lo"] <= 0.7 <= e["ci_hi"]
    assert 0.90 <= hits / reps <= 0.99


def test_missing_cell_gives_no_effect_and_is_left_out_of_the_pool(fact_runs):
    r = fact_runs.runs
    drop = (r["object"] == "cube_large") & (r["cpg"] == "H") & (r["hand_scale"] == 1.0) \
        & (r["opposition"] == "fixed")
    t = fx.factorial_table(r[~drop])
    assert np.isnan(_row(t, "cube_large", "H", "hand_scale:opposition")["mean"])
    assert _row(t, "cube_large", "H", "hand_scale=1.0, opposition=fixed")["n"] == 0
    assert _row(t, "all", "all", "hand_scale")["n_blocks"] == 3


def _with_pooled(t, effect, lo, hi):
    """``t`` with the pooled ``effect``'s interval set to [lo, hi] (its estimate at the middle)."""
    t = t.copy()
    at = (t["kind"] == "effect") & (t["object"] == "all") & (t["effect"] == effect)
    t.loc[at, ["ci_lo", "ci_hi", "mean"]] = lo, hi, (lo + hi) / 2
    return t


def test_verdict_applies_the_rule_to_the_pooled_intervals(table):
    assert fx.verdict(table) == "size, not opposition"       # size −0.9, opposition 0 by construction
    outcomes = {((-1.0, -0.5), (-0.3, 0.4)): "size, not opposition",
                ((-0.2, 0.5), (-0.9, -0.1)): "opposition, not size",
                ((-0.2, 0.5), (-0.3, 0.4)): "neither",
                ((-1.0, -0.5), (0.2, 0.6)): "both (the fixed thumb better)",
                ((0.1, 0.5), (-0.3, 0.4)): "size, not opposition (the DLR's size better)"}
    for (size, opposition), said in outcomes.items():
        t = _with_pooled(_with_pooled(table, "hand_scale", *size), "opposition", *opposition)
        assert fx.verdict(t) == said, (size, opposition)
    assert fx.verdict(table, hand="dlr") is None                # no such hand in the table
    one_seed = table[table["kind"] == "cell"]                   # no effect rows: no answer
    assert fx.verdict(one_seed) is None


# --- the plot ---------------------------------------------------------------------------------

def test_interaction_plot_panels_lines_labels(table):
    fig = plot_interaction(table)
    try:
        axes = fig.axes
        assert len(axes) == 2 * 2 + 1                    # CPG rows × object columns + pooled
        titles = [a.get_title() for a in axes]
        assert titles[:4] == ["sphere_small · CPG-C", "cube_large · CPG-C",
                              "sphere_small · CPG-H", "cube_large · CPG-H"]
        assert titles[4].startswith("pooled (4")
        for ax in axes:
            assert [t.get_text() for t in ax.get_xticklabels()] == ["iCub size", "DLR size"]
            conts = ax.containers
            assert [c.get_label() for c in conts] == ["opposition active", "opposition fixed"]
            assert any(t.get_text().startswith("interaction ") for t in ax.texts)
        # data: sphere_small · CPG-C, the 'fixed' line
        base, s_eff, inter = BLOCKS[(("sphere", "small"), "C")]
        y = axes[0].containers[1].lines[0].get_ydata()
        assert np.allclose(y, [truth(base, s_eff, inter, s, "fixed") for s in SCALES], atol=1e-5)
        assert [t.get_text() for t in fig.legends[0].get_texts()] == ["opposition active",
                                                                      "opposition fixed"]
        assert fig.get_suptitle().startswith("Size × thumb opposition — iCub")
    finally:
        plt.close(fig)


def test_scale_labels_generic_for_other_values():
    assert fx.scale_label(1.0, "icub") == "iCub size" and fx.scale_label(1.62, "icub") == "DLR size"
    assert fx.scale_label(1.0, "dlr") == "DLR size" and fx.scale_label(1 / 1.62, "dlr") == "iCub size"
    assert fx.scale_label(1.3, "icub") == "scale ×1.3"
    rows = [{"hand": "icub", "object": "o", "cpg": "C", "hand_scale": a, "opposition": b,
             "finished": True, "seed": i, "final_reward": 1.0 + i}
            for a in (1.0, 1.3) for b in OPPS for i in range(2)]
    fig = plot_interaction(fx.factorial_table(pd.DataFrame(rows)))
    try:
        assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["iCub size", "scale ×1.3"]
    finally:
        plt.close(fig)


# --- draw_all ---------------------------------------------------------------------------------

@pytest.mark.slow
def test_draw_all_writes_the_factorial(fact_runs, tmp_path):
    done = analysis.draw_all(fact_runs, tmp_path, details=False, quiet=True)
    assert {"factorial_table", "factorial_icub"} <= set(done)
    files = {f.name for f in done["factorial_table"]["files"] + done["factorial_icub"]["files"]}
    assert files == {"factorial.csv", "factorial.md", "factorial_icub.png", "factorial_icub.pdf"}
    for f in done["factorial_table"]["files"] + done["factorial_icub"]["files"]:
        assert f.is_file() and f.stat().st_size > 0
    csv = pd.read_csv(tmp_path / "factorial.csv")
    assert len(csv) == len(done["factorial_table"]["data"]) == (len(BLOCKS) + 1) * (4 + 3)
    md = (tmp_path / "factorial.md").read_text()
    assert md.startswith("### iCub — size × thumb opposition")
    assert "| iCub size, opposition active |" in md and "| interaction |" in md
    assert "| pooled | all |" in md and "1 unfinished" in md and "Welch" in md
    assert "`analysis.factorial.verdict`: **size, not opposition**." in md


@pytest.mark.slow
def test_draw_all_draws_no_factorial_for_an_ordinary_sweep(tmp_path):
    # iCub (active) and DLR (fixed), both at scale 1: opposition varies only across hands
    syn.write_sweep(tmp_path / "sweep", hands=("icub", "dlr"), shapes=("sphere",), sizes=("small",),
                    cpgs=("C", "H"), seeds=(0,), n_trials=N_TRIALS, rollout_trials=[])
    # and an iCub opposition-only ablation (one scale)
    for j, opp in enumerate(OPPS):
        write_factorial_run(tmp_path / "ablation" / str(j), "sphere", "small", "H", 0, 1.0, opp, 3.0)
    r = analysis.load_runs(tmp_path, quiet=True)
    assert fx.factorial_hands(r) == []
    done = analysis.draw_all(r, tmp_path / "figs", details=False, quiet=True)
    assert not any(n.startswith("factorial") for n in done)
    assert not list((tmp_path / "figs").glob("factorial*"))


@pytest.mark.slow
def test_the_experiment_run_small_for_real_feeds_the_factorial(tmp_path):
    """+experiment=opposition_vs_size through run.py and the real physics (one object, CPG, seed; a few
    short trials): four runs, one per cell, whose final rewards the factorial's cells and effects are."""
    import json
    import subprocess
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), "+experiment=opposition_vs_size", "-m",
                          "object=sphere_small", "cpg=C", "seed=0", "trials=4", "task.steps=30"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    sweep = tmp_path / "outputs" / "multirun" / "opposition_vs_size"
    final = {}
    for scale in SCALES:
        for opp in OPPS:
            d = sweep / (f"cpg=C,hand.scale={scale},hand.thumb.opposition={opp},"
                         "object=sphere_small,seed=0,task.steps=30,trials=4")
            final[scale, opp] = json.loads((d / "result.json").read_text())["final_reward"]
    t = fx.factorial_table(analysis.load_runs(sweep, quiet=True))
    block = t[(t["object"] == "sphere_small") & (t["cpg"] == "C")]
    cells = block[block["kind"] == "cell"]
    assert len(cells) == 4 and set(cells["n"]) == {1}
    for _, c in cells.iterrows():
        assert c["mean"] == pytest.approx(final[float(c["hand_scale"]), c["opposition"]])
    a0b0, a0b1, a1b0, a1b1 = (final[s, o] for s in SCALES for o in OPPS)
    effects = block[block["kind"] == "effect"].set_index("effect")["mean"]
    assert effects["hand_scale"] == pytest.approx(((a1b0 - a0b0) + (a1b1 - a0b1)) / 2)
    assert effects["opposition"] == pytest.approx(((a0b1 - a0b0) + (a1b1 - a1b0)) / 2)
    assert effects["hand_scale:opposition"] == pytest.approx((a1b1 - a1b0) - (a0b1 - a0b0))
    assert len({round(v, 9) for v in final.values()}) == 4   # four different hands, four different numbers
