"""analysis/ beyond the paper: several learners side by side, runs that differ in hand size or
thumb opposition kept apart, and learning across objects (analysis/across_objects.py) — on synthetic
run folders with known numbers, and on one small real curriculum run beside a real per-object run."""

from __future__ import annotations

import json
import math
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

import analysis  # noqa: E402
from analysis import across_objects as ao  # noqa: E402
from analysis import tables  # noqa: E402
from analysis.figures import across_objects as fao  # noqa: E402
from analysis.figures import learners as fl  # noqa: E402
from analysis.figures import rewards  # noqa: E402
from analysis.figures.final_reward import plot_final_reward_heatmap  # noqa: E402
from analysis.figures.common import plt  # noqa: E402
from analysis.selection import moving_average  # noqa: E402

# --- several learners -------------------------------------------------------------------------

LEVEL = {"actor_critic": 1.0, "cma_es": 2.0, "random_search": 0.0}
# trials per (CPG, learner, seed): CPG-C runs differ in length (shortest finished: 40), CPG-H do not
LENGTHS = {("C", "actor_critic"): (60, 60), ("C", "cma_es"): (40, 40), ("C", "random_search"): (50, 45),
           ("H", "actor_critic"): (60, 60), ("H", "cma_es"): (60, 60), ("H", "random_search"): (60, 60)}
EQUAL = {"C": 40, "H": 60}
LR_OBJECTS = (("sphere", "small"), ("cube", "large"))


CPG_OFFSET = {"C": 0.0, "H": 0.5}


def known_rewards(learner, cpg, seed, n):
    """reward(t) = learner level + CPG offset + 0.01·t + 0.1·seed."""
    return LEVEL[learner] + CPG_OFFSET[cpg] + 0.01 * np.arange(n) + 0.1 * seed


def tail_mean(r, n):
    """The final reward over the first n trials: the mean of their last 5% (at least one)."""
    r = r[:n]
    return float(np.mean(r[-max(1, math.ceil(0.05 * n)):]))


@pytest.fixture(scope="module")
def lr_dir(tmp_path_factory):
    """iCub × {small sphere, large cube} × {C, H} × 3 learners × seeds 0, 1 (known rewards), plus an
    unfinished, short cma_es run (seed 2) that must not cut the others."""
    root = tmp_path_factory.mktemp("learners") / "sweep"
    job = 0
    for shape, size in LR_OBJECTS:
        for (cpg, learner), lengths in LENGTHS.items():
            for seed, n in enumerate(lengths):
                syn.write_run(root / str(job), "icub", shape, size, cpg, seed, n, rollout_trials=[],
                              learner=learner, rewards=known_rewards(learner, cpg, seed, n),
                              extra_overrides=[f"learner={learner}"])
                job += 1
    syn.write_run(root / str(job), "icub", "sphere", "small", "C", 2, 40, rollout_trials=[],
                  learner="cma_es", finished=False, rewards=known_rewards("cma_es", "C", 2, 40))
    return root


@pytest.fixture(scope="module")
def lr_runs(lr_dir):
    return analysis.load_runs(lr_dir, quiet=True)


def test_learner_curves_a_line_per_learner_and_cpg_cut_to_equal_trials(lr_runs):
    assert fl.learner_hands(lr_runs) == ["icub"]
    d = fl.learner_curve_data(lr_runs, "icub", window=1)
    assert set(zip(d["object"], d["cpg"], d["learner"])) == {
        (f"{sh}_{sz}", c, lr) for sh, sz in LR_OBJECTS for c, lr in LENGTHS}
    for (obj, cpg, learner), g in d.groupby(["object", "cpg", "learner"]):
        n = EQUAL[cpg]
        assert g["trial"].tolist() == list(range(n)), (obj, cpg, learner)   # cut to the shortest
        assert (g["trials"] == n).all() and (g["n_seeds"] == 2).all()       # unfinished seed 2 left out
        want = LEVEL[learner] + CPG_OFFSET[cpg] + 0.01 * np.arange(n) + 0.05   # mean of seeds 0, 1
        assert np.allclose(g["mean"], want)
        assert np.allclose(g["hi"] - g["mean"], np.std([0.0, 0.1], ddof=1))
    # with smoothing: one point by hand
    d5 = fl.learner_curve_data(lr_runs, "icub", window=5, band="minmax")
    e = d5[(d5["object"] == "cube_large") & (d5["cpg"] == "C") & (d5["learner"] == "random_search")
           & (d5["trial"] == 30)].iloc[0]
    vals = [moving_average(known_rewards("random_search", "C", s, LENGTHS[("C", "random_search")][s]), 5)[30]
            for s in (0, 1)]
    assert (e["mean"], e["lo"], e["hi"]) == pytest.approx((np.mean(vals), min(vals), max(vals)))


def test_learner_figure_colour_by_learner_style_by_cpg(lr_runs):
    d = fl.learner_curve_data(lr_runs, "icub", window=1)
    fig = fl.plot_learner_curves(d, "icub", 1, runs_df=lr_runs.runs)
    axes = fig.axes
    assert len(axes) == 9 and axes[0].get_title() == "small sphere (40, 60 trials)"
    lines = axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == [
        "actor_critic · CPG-C", "cma_es · CPG-C", "random_search · CPG-C",
        "actor_critic · CPG-H", "cma_es · CPG-H", "random_search · CPG-H"]
    colours = {ln.get_label().split(" · ")[0]: set() for ln in lines}
    for ln in lines:
        colours[ln.get_label().split(" · ")[0]].add(matplotlib.colors.to_hex(ln.get_color()))
    assert all(len(c) == 1 for c in colours.values()) and len(set.union(*colours.values())) == 3
    assert [ln.get_linestyle() for ln in lines] == ["--"] * 3 + ["-"] * 3      # CPG-C dashed, H solid
    assert [max(ln.get_xdata()) for ln in lines] == [39] * 3 + [59] * 3
    assert np.allclose(lines[1].get_ydata(), 2.0 + 0.01 * np.arange(40) + 0.05)
    assert axes[1].texts[0].get_text() == "no runs"
    plt.close(fig)


@pytest.mark.slow
def test_learners_csv_reuses_the_final_reward_table_at_equal_trials(lr_runs, tmp_path):
    t = fl.learner_table(lr_runs)
    assert list(t.columns) == fl.CSV_COLUMNS and len(t) == 2 * 2 * 3
    for _, e in t.iterrows():
        n = EQUAL[e["cpg"]]
        finals = [tail_mean(known_rewards(e["learner"], e["cpg"], s, LENGTHS[(e["cpg"], e["learner"])][s]), n)
                  for s in (0, 1)]
        assert e["trials"] == n and e["n"] == 2 and e["seeds"] == "0 1"
        assert e["mean"] == pytest.approx(np.mean(finals))
        assert e["std"] == pytest.approx(np.std(finals, ddof=1))
    unf = t[t["n_unfinished"] > 0]
    assert unf[["object", "cpg", "learner"]].values.tolist() == [["sphere_small", "C", "cma_es"]]
    # the best CPG is picked per object and learner
    assert t.groupby(["object", "learner"])["best"].sum().eq(1).all()
    done = fl.draw_learners(lr_runs, tmp_path, window=3, formats=("png",))
    assert [n for n, _f, _d in done] == ["learners_table", "learners_icub"]
    back = pd.read_csv(tmp_path / "learners.csv")
    assert len(back) == 12 and np.allclose(back["mean"], t["mean"], atol=1e-4)


def test_final_reward_table_and_curves_split_by_learner(lr_runs):
    t = tables.final_reward_table(lr_runs)
    assert len(t) == 12 and set(t["learner"]) == set(LEVEL)
    e = t[(t["object"] == "sphere_small") & (t["cpg"] == "C") & (t["learner"] == "actor_critic")].iloc[0]
    assert e["mean"] == pytest.approx(np.mean([tail_mean(known_rewards("actor_critic", "C", s, 60), 60)
                                               for s in (0, 1)]))        # its own 60 trials, not cut
    assert e["paper"] == 4.50
    assert t.groupby(["object", "learner"])["best"].sum().eq(1).all()
    md = tables.to_markdown(t)
    heads = [ln for ln in md.splitlines() if ln.startswith("### ")]
    assert heads == ["### iCub — actor_critic (paper's Table 3)", "### iCub — cma_es (paper's Table 3)",
                     "### iCub — random_search (paper's Table 3)"]
    fig = plot_final_reward_heatmap(t, "icub")
    assert [x.get_text() for x in fig.axes[0].get_yticklabels()][:3] == [
        "small sphere · actor_critic", "small sphere · cma_es", "small sphere · random_search"]
    assert sum(p.get_label() == "best" for p in fig.axes[0].patches) == 6
    plt.close(fig)

    d = rewards.reward_curve_data(lr_runs, "icub", window=1)
    assert set(zip(d["cpg"], d["learner"])) == set(LENGTHS)
    e = d[(d["object"] == "cube_large") & (d["cpg"] == "H") & (d["learner"] == "cma_es")]
    assert np.allclose(e["mean"], 2.5 + 0.01 * np.arange(60) + 0.05)     # not mixed with other learners
    fig = rewards.plot_reward_curves(d, "icub", 1, runs_df=lr_runs.runs)
    lines = fig.axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == [f"CPG-{c} · {lr}" for c in ("C", "H") for lr in LEVEL]
    assert [ln.get_linestyle() for ln in lines] == ["-", "--", ":"] * 2
    plt.close(fig)


def test_scale_and_opposition_levels_are_kept_apart(tmp_path):
    for job, (scale, opp, level) in enumerate([(1.0, "active", 1.0), (1.0, "active", 1.0),
                                               (1.62, "active", 3.0), (1.62, "active", 3.0),
                                               (1.0, "fixed", 5.0)]):
        syn.write_run(tmp_path / str(job), "icub", "sphere", "small", "H", job % 2, 20, rollout_trials=[],
                      hand_cfg={"scale": scale, "thumb": {"opposition": opp}}, rewards=np.full(20, level))
    r = analysis.load_runs(tmp_path, quiet=True)
    t = tables.final_reward_table(r)
    assert t[["hand_scale", "opposition", "mean", "n"]].values.tolist() == [
        [1.0, "active", 1.0, 2], [1.0, "fixed", 5.0, 1], [1.62, "active", 3.0, 2]]
    assert "### iCub — scale 1.62, opposition active" in tables.to_markdown(t)
    d = rewards.reward_curve_data(r, "icub", window=1)
    assert sorted(d.groupby(["hand_scale", "opposition"])["mean"].first().tolist()) == [1.0, 3.0, 5.0]
    fig = rewards.plot_reward_curves(d, "icub", 1, runs_df=r.runs)
    assert [ln.get_label() for ln in fig.axes[0].get_lines()] == [
        "CPG-H · scale 1, opposition active", "CPG-H · scale 1, opposition fixed",
        "CPG-H · scale 1.62, opposition active"]
    plt.close(fig)
    assert fl.learner_hands(r) == []          # one learner: no learner figure


@pytest.mark.parametrize("key, group, levels, label", [
    ("hinge_damping", "object", (None, 0.0, 1e-3, 1e-3), "hinge damping 0.001"),
    ("initial_phase", "cpg", (None, "zero", "locked", "locked"), "phases start locked"),
    ("friction", "object", (None, 1.0, 0.3, 0.3), "friction 0.3"),
    ("engine", "physics", (None, "pybullet", "mujoco", "mujoco"), "mujoco"),
    ("hinge_friction", "object", (None, 0.0, 0.01, 0.01), "hinge friction 0.01"),
    ("reward_unit", "task", (None, "turn", "rad", "rad"), "reward in rad")])
def test_modelling_ablation_levels_are_kept_apart(tmp_path, key, group, levels, label):
    """A modelling ablation (object.hinge_damping, cpg.initial_phase, object.friction), another engine
    (physics.engine), hinge friction or reward unit is never averaged with the default runs; a config
    without the key is at the schema's default level, and the default's rows come first (friction: 1.0
    before the lower 0.3)."""
    for job, (level, reward) in enumerate(zip(levels, (10.0, 12.0, 2.0, 4.0))):
        syn.write_run(tmp_path / str(job), "dlr", "cube", "large", "C", job, 20, rollout_trials=[],
                      **({} if level is None else {f"{group}_cfg": {key: level}}),
                      rewards=np.full(20, reward))
    r = analysis.load_runs(tmp_path, quiet=True)
    t = tables.final_reward_table(r)
    assert t[[key, "mean", "n"]].values.tolist() == [[levels[1], 11.0, 2], [levels[2], 3.0, 2]]
    assert f"### DLR/HIT II — {label}" in tables.to_markdown(t)
    d = rewards.reward_curve_data(r, "dlr", window=1)
    assert sorted(d.groupby(key)["mean"].first().tolist()) == [3.0, 11.0]


# --- learning across objects ------------------------------------------------------------------

OBJS = ("sphere_small", "sphere_medium", "cube_medium", "cube_large")
EVAL = {"sphere_small": 1.0, "sphere_medium": 2.0, "cube_medium": 3.0, "cube_large": 4.0}
HELD = ("cube_medium", "sphere_medium")
N_CUR = 30


def cur_eval(seed):
    return {o: v + 0.1 * seed for o, v in EVAL.items()}


@pytest.fixture(scope="module")
def cur_dir(tmp_path_factory):
    """Curriculum runs (4 objects, 2 held-out choices × seeds 0-2, 30 trials, eval every 10) with
    known noise-free rewards, an unfinished one (seed 3); per-object runs of cube_medium: seeds 0, 1
    match (noise-free 5, 6), seed 2 three times unmatched (other trials, other hand scale, other
    task config)."""
    root = tmp_path_factory.mktemp("across") / "out"
    for held in HELD:
        for seed in (0, 1, 2):
            syn.write_run(root / "curriculum" / f"{held}_{seed}", "icub", "sphere", "small", "H", seed, N_CUR,
                          curriculum=OBJS, held_out=held, eval_every=10, eval_rewards=cur_eval(seed))
    syn.write_run(root / "curriculum" / "cube_medium_3", "icub", "sphere", "small", "H", 3, N_CUR,
                  curriculum=OBJS, held_out="cube_medium", eval_every=10, eval_rewards=cur_eval(3),
                  finished=False)
    for seed in (0, 1):
        syn.write_run(root / "per_object" / str(seed), "icub", "cube", "medium", "H", seed, N_CUR,
                      rollout_trials=[N_CUR - 1], final_reward_eval=5.0 + seed)
    syn.write_run(root / "other" / "trials", "icub", "cube", "medium", "H", 2, 40, rollout_trials=[],
                  final_reward_eval=9.0)
    syn.write_run(root / "other" / "scale", "icub", "cube", "medium", "H", 2, N_CUR, rollout_trials=[],
                  final_reward_eval=9.0, hand_cfg={"scale": 1.62})
    p = syn.write_run(root / "other" / "task", "icub", "cube", "medium", "H", 2, N_CUR, rollout_trials=[],
                      final_reward_eval=9.0)
    cfg = OmegaConf.load(p / ".hydra" / "config.yaml")
    cfg.task = {"steps": 40}
    OmegaConf.save(cfg, p / ".hydra" / "config.yaml")
    return root


@pytest.fixture(scope="module")
def cur_runs(cur_dir):
    return analysis.load_runs(cur_dir, quiet=True)


def test_loader_flags_curriculum_runs(cur_runs):
    r = cur_runs.runs
    c = r[r["curriculum"]]
    assert len(c) == 7 and (~r.loc[~r["curriculum"], "curriculum"]).all()
    assert set(c["object"]) == {"curriculum"} and set(c["shape"]) == {"mixed"}     # not the placeholder
    assert c.set_index("run").loc["curriculum/sphere_medium_1", "held_out"] == "sphere_medium"
    assert c["trained_on"].iloc[0].split() == [o for o in OBJS if o != c["held_out"].iloc[0]]
    assert r.loc[~r["curriculum"], "held_out"].isna().all()
    assert (c["n_rollouts"] == 0).all()
    assert set(cur_runs.trials.loc[cur_runs.trials["run"] == "curriculum/cube_medium_0", "trial_object"]) <= {
        "sphere_small", "sphere_medium", "cube_large"}
    # the ordinary table and curves leave the curriculum runs out
    t = tables.final_reward_table(cur_runs)
    assert set(t["object"]) == {"cube_medium"} and t["n"].sum() == 5
    assert set(rewards.reward_curve_data(cur_runs, "icub", 1)["object"]) == {"cube_medium"}


def test_held_out_table_values_and_per_object_match(cur_runs):
    t = ao.held_out_table(cur_runs)
    assert list(t.columns) == ao.COLUMNS and len(t) == 7
    t = t.set_index("run")
    for held in HELD:
        for seed in (0, 1, 2):
            e = t.loc[f"curriculum/{held}_{seed}"]
            trained = [o for o in OBJS if o != held]
            assert e["finished"] and e["held_out"] == held and e["eval_trial"] == N_CUR - 1
            assert e["held_out_reward_eval"] == pytest.approx(EVAL[held] + 0.1 * seed)
            assert e["trained_reward_eval"] == pytest.approx(np.mean([EVAL[o] for o in trained]) + 0.1 * seed)
            assert e["n_trained"] == 3
            if held == "cube_medium" and seed < 2:
                po = cur_runs.runs.set_index("run").loc[f"per_object/{seed}"]
                assert e["per_object_run"] == f"per_object/{seed}" and e["n_matches"] == 1
                assert e["per_object_reward_eval"] == 5.0 + seed
                assert e["per_object_final_reward"] == pytest.approx(po["final_reward"])
                assert e["gap"] == pytest.approx(3.0 + 0.1 * seed - 5.0 - seed)
            else:   # seed 2: other trials / hand scale / task config; sphere_medium: no run at all
                assert pd.isna(e["per_object_run"]) and np.isnan(e["per_object_reward_eval"])
    u = t.loc["curriculum/cube_medium_3"]
    assert not u["finished"] and u["eval_trial"] == 9                   # its last evaluation so far
    assert u["held_out_reward_eval"] == pytest.approx(3.3 * 10 / N_CUR)
    assert u["per_object_run"] is None or pd.isna(u["per_object_run"])   # no per-object seed 3

    s = ao.held_out_summary(t.reset_index())
    assert list(s.columns) == ao.SUMMARY_COLUMNS
    assert s["held_out"].tolist() == ["cube_medium", "sphere_medium"]
    c = s.iloc[0]
    assert (c["n"], c["n_unfinished"], c["seeds"], c["n_matched"]) == (3, 1, "0 1 2", 2)
    assert (c["held_out_mean"], c["held_out_std"]) == pytest.approx((3.1, 0.1))
    assert (c["per_object_mean"], c["per_object_std"]) == pytest.approx((5.5, np.std([5, 6], ddof=1)))
    assert c["gap_mean"] == pytest.approx(np.mean([-2.0, -2.9]))
    assert s.iloc[1]["n_matched"] == 0 and np.isnan(s.iloc[1]["per_object_mean"])


def test_across_objects_figures_draw_their_data(cur_runs):
    t = ao.held_out_table(cur_runs)
    s = ao.held_out_summary(t)
    fig = fao.plot_held_out(s, "icub", t)
    ax = fig.axes[0]
    bars = {b.get_label(): [p.get_height() for p in b.patches] for b in ax.containers
            if hasattr(b, "patches")}
    assert bars[ao.ACROSS] == pytest.approx([3.1, 2.1]) and bars[ao.PER_OBJECT] == pytest.approx([5.5, 0.0])
    assert [x.get_text() for x in ax.get_xticklabels()] == ["cube_medium", "sphere_medium"]
    assert ax.get_title() == "CPG-H"
    plt.close(fig)

    d = ao.eval_curve_data(cur_runs, "icub")
    assert set(d["held_out"]) == set(HELD)
    assert set(d["series"]) == {*OBJS, ao.TRAINED_MEAN}
    assert (d["is_held_out"] == (d["series"] == d["held_out"])).all()
    e = d[(d["held_out"] == "cube_medium") & (d["series"] == "cube_medium")].set_index("trial")
    assert e.index.tolist() == [0, 9, 19, 29]
    assert e.loc[29, "mean"] == pytest.approx(3.1) and e.loc[29, "n_seeds"] == 3
    assert e.loc[9, "mean"] == pytest.approx(np.mean([3.0 + 0.1 * s for s in range(4)]) * 10 / N_CUR)
    assert e.loc[9, "n_seeds"] == 4                                       # the unfinished run too
    m = d[(d["held_out"] == "sphere_medium") & (d["series"] == ao.TRAINED_MEAN)].set_index("trial")
    assert m.loc[29, "mean"] == pytest.approx(np.mean([1.0, 3.0, 4.0]) + 0.1)
    fig = fao.plot_eval_curves(d, "icub")
    axes = [a for a in fig.axes if a.get_visible() and a.axison]
    assert [a.get_title() for a in axes] == [f"held out: {h} · CPG-H" for h in HELD]
    held = [ln for ln in axes[0].get_lines() if ln.get_label() == "cube_medium (held out)"]
    assert len(held) == 1 and held[0].get_linewidth() > 2
    assert np.allclose(held[0].get_ydata(), e["mean"])
    assert len(axes[0].get_lines()) == len(OBJS) + 1
    plt.close(fig)


@pytest.mark.slow
def test_draw_all_hooks_across_objects_only_with_curriculum_runs(cur_runs, lr_runs, tmp_path):
    done = analysis.draw_all(cur_runs, tmp_path / "a", window=3, details=False,
                             formats=("png",), quiet=True)
    assert {"across_objects_table", "across_objects_summary", "across_objects_icub",
            "across_objects_curves_icub"} <= set(done)
    assert (tmp_path / "a" / "across_objects_icub.png").is_file()
    assert len(pd.read_csv(tmp_path / "a" / "across_objects.csv")) == 7
    assert "curriculum" not in set(done["reward_curves_icub"]["data"]["object"])
    assert "curriculum" not in set(done["final_reward_table"]["data"]["object"])
    done = analysis.draw_all(lr_runs, tmp_path / "b", window=3, details=False,
                             formats=("png",), quiet=True)
    assert not any(n.startswith("across_objects") for n in done)
    assert {"learners_table", "learners_icub"} <= set(done)


# --- a real curriculum run beside a real per-object run ----------------------------------------

SMALL = ["trials=12", "task.steps=40", "eval_every=6", "checkpoint_every=6"]


@pytest.mark.slow
def test_real_curriculum_run_against_a_real_per_object_run(tmp_path):
    from conftest import compose_config
    from cpg_lab.app.experiment import run_experiment

    made = {}
    for name, overrides in (("across", ["+experiment=across_objects", "curriculum.held_out=cube_medium"]),
                            ("cube_medium", ["object=cube_medium"])):
        cfg = compose_config([*overrides, *SMALL])
        run_dir = tmp_path / "runs" / name
        (run_dir / ".hydra").mkdir(parents=True)
        OmegaConf.save(cfg, run_dir / ".hydra" / "config.yaml")     # what Hydra writes for run.py
        made[name] = run_experiment(cfg, run_dir)
    runs = analysis.load_runs(tmp_path / "runs", quiet=True)
    info = runs.runs.set_index("run")
    assert info.loc["across", "curriculum"] and info.loc["across", "held_out"] == "cube_medium"
    assert not info.loc["cube_medium", "curriculum"] and info.loc["cube_medium", "object"] == "cube_medium"
    t = ao.held_out_table(runs)
    assert len(t) == 1
    e = t.iloc[0]
    across, single = made["across"], made["cube_medium"]
    assert e["held_out_reward_eval"] == pytest.approx(across["final_reward_eval_by_object"]["cube_medium"])
    assert e["trained_reward_eval"] == pytest.approx(across["final_reward_eval"])
    assert e["per_object_run"] == "cube_medium" and e["trials"] == 12
    assert e["per_object_reward_eval"] == pytest.approx(single["final_reward_eval"])
    assert e["per_object_final_reward"] == pytest.approx(single["final_reward"])
    assert np.isfinite(e["held_out_reward_eval"]) and np.isfinite(e["per_object_reward_eval"])
    d = ao.eval_curve_data(runs, "icub")
    assert sorted(d["trial"].unique()) == [0, 5, 11] and d["series"].nunique() == 10
    json.dumps(t.to_dict("records"), default=str)   # plain values
    # its held-out object's rollout replays in that object's simulation (python -m cpg_lab.replay)
    from cpg_lab.replay import replay
    rep = replay(tmp_path / "runs" / "across", object_name="cube_medium")
    assert rep.config.object.name == "cube_medium" and rep.rollout.trial == 11
    assert rep.q_des_equal and rep.matches


def test_rollout_figures_and_table5_come_per_engine(tmp_path):
    """Two engines read together: every rollout figure (its representative seed chosen among one
    engine's runs), the out vector and Table 5's rows are the engine's own, named by it; the paper's
    figure index lists both engines' files."""
    from analysis import bounds, report
    for engine, level in (("pybullet", 1.0), ("mujoco", 9.0)):
        for job, (size, seed) in enumerate([(s, k) for s in ("small", "large") for k in (0, 1, 2)]):
            syn.write_run(tmp_path / engine / str(job), "dlr", "sphere", size, "H", seed, 20,
                          rewards=np.full(20, level + seed), physics_cfg={"engine": engine})
    r = analysis.load_runs(tmp_path, quiet=True)
    engine_of = dict(zip(r.runs["run"], r.runs["engine"]))
    done = analysis.draw_all(r, tmp_path / "fig", window=1, details="paper", formats=("png",), quiet=True)
    for engine in ("pybullet", "mujoco"):
        for name in (f"contacts_dlr_sphere_large_{engine}", f"gates_dlr_sphere_small_{engine}"):
            assert {engine_of[x] for x in done[name]["data"]["run"]} == {engine}, name
        picked = done[f"contacts_dlr_sphere_large_{engine}"]["data"]["run"].unique()
        assert [r.runs.set_index("run").loc[x, "seed"] for x in picked] == [1]     # the median of its own 3 seeds
        assert (tmp_path / "fig" / f"out_vector_{engine}.png").is_file()
    assert "contacts_dlr_sphere_large" not in done
    t5 = bounds.table5_comparison(r)
    ours = t5[t5["source"] == "run"]
    assert ours.groupby("object")["engine"].apply(list).tolist() == [["pybullet"] * 3 + ["mujoco"] * 3] * 2
    md = bounds.table5_markdown(t5)
    assert "| small sphere | seed 2 · mujoco |" in md and "| large sphere | seed 0 · pybullet |" in md
    index = report.paper_figure_index(r, done).set_index("figure")
    assert index.loc[11, "ours"] == "contacts_dlr_sphere_large_pybullet.png, contacts_dlr_sphere_large_mujoco.png"
    assert index.loc[10, "ours"].startswith("reward_curves_dlr")
