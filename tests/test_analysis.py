"""analysis/: loading run folders, the data behind every figure and table, the CLI, the notebook."""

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

import analysis  # noqa: E402
from analysis import measures, paper_values, tables  # noqa: E402
from analysis.figures import gates, rewards, rollouts  # noqa: E402
from analysis.figures.final_reward import plot_final_reward_heatmap  # noqa: E402
from analysis.selection import moving_average  # noqa: E402
from analysis.keys import SIZE_M  # noqa: E402

N_TRIALS = 120


@pytest.fixture(scope="session")
def grid(tmp_path_factory):
    """iCub 3×3 objects × 4 CPGs × 2 seeds (a Hydra-like sweep); job 1 (small sphere, S, seed 1)
    is unfinished."""
    root = tmp_path_factory.mktemp("grid") / "sweep"
    syn.write_sweep(root, hands=("icub",), seeds=(0, 1), n_trials=N_TRIALS, unfinished=(1,),
                    rollout_trials=[0, N_TRIALS - 1])
    return root


@pytest.fixture(scope="session")
def grid_runs(grid):
    return analysis.load_runs(grid, quiet=True)


@pytest.fixture(scope="session")
def small(tmp_path_factory):
    """A mixture: a DLR sweep over the three spheres (H and C, 2 seeds) plus one single iCub run."""
    base = tmp_path_factory.mktemp("small")
    syn.write_sweep(base / "dlr", hands=("dlr",), shapes=("sphere",), cpgs=("C", "H"), seeds=(0, 1),
                    n_trials=80)
    syn.write_run(base / "single", "icub", "cube", "large", "C", 3, 80,
                  extra_overrides=["hand.thumb.opposition=fixed"])
    return base


# --- loading ----------------------------------------------------------------------------------

def test_load_sweep_keys_overrides_and_frames(grid_runs):
    r = grid_runs
    assert len(r.runs) == 72 and r.runs["run"].is_unique
    assert len(r.trials) == 71 * N_TRIALS + N_TRIALS // 2        # the unfinished run wrote half
    for col in ("hand", "object", "shape", "size", "cpg", "learner", "seed", "finished",
                "override.hand", "override.object", "override.cpg", "override.seed"):
        assert col in r.trials.columns and col in r.runs.columns
    assert set(r.runs["size"]) == {"small", "medium", "large"}     # from size in metres
    assert set(r.runs["shape"]) == {"sphere", "cylinder", "cube"}
    assert set(r.runs["cpg"]) == {"S", "M", "C", "H"} and set(r.runs["seed"]) == {0, 1}
    assert np.allclose(sorted(r.runs["size_m"].unique()), sorted(SIZE_M.values()))
    one = r.runs.set_index("run").loc["5"]
    assert (one["hand"], one["object"], one["cpg"], one["seed"]) == ("icub", "sphere_small", "C", 1)
    assert one["override.object"] == "sphere_small" and one["override.seed"] == "1"
    t = r.trials[r.trials["run"] == "5"]
    assert (t["object"] == "sphere_small").all() and (t["cpg"] == "C").all()
    assert t["trial"].tolist() == list(range(N_TRIALS))
    # rollouts: one row per run × step, keyed
    ro = r.rollouts
    assert len(ro) == 2 * 71 * 300 + 300                           # the unfinished run: trial 0 only
    assert {"run", "rollout_trial", "step", "contact", "q.FE_I", "tip.index.x", "cpg"} <= set(ro.columns)
    assert sorted(ro["rollout_trial"].unique()) == [0, N_TRIALS - 1]
    assert r.rollout("5")["rollout_trial"].iloc[0] == N_TRIALS - 1  # the last by default


def test_final_reward_is_mean_of_last_5_percent(grid_runs, grid):
    raw = pd.read_parquet(grid / "7" / "trials.parquet")
    k = math.ceil(0.05 * N_TRIALS)
    assert grid_runs.runs.set_index("run").loc["7", "final_reward"] == pytest.approx(
        raw["reward"].iloc[-k:].mean())


def test_mixture_of_sweep_and_single_run(small, capsys):
    r = analysis.load_runs([small / "dlr", small / "single"])
    out = capsys.readouterr().out
    assert "13 runs" in out and "unfinished" not in out
    assert set(r.runs["hand"]) == {"dlr", "icub"} and r.runs["run"].is_unique
    single = r.runs[r.runs["hand"] == "icub"].iloc[0]
    assert single["override.hand.thumb.opposition"] == "fixed" and single["seed"] == 3
    assert pd.isna(r.runs[r.runs["hand"] == "dlr"]["override.hand.thumb.opposition"]).all()
    # a single run folder given directly, and a parent of everything
    assert len(analysis.load_runs(small / "single", quiet=True).runs) == 1
    assert len(analysis.load_runs(small, quiet=True).runs) == 13


def test_unfinished_flagged_printed_and_excluded(grid, capsys):
    r = analysis.load_runs(grid)
    out = capsys.readouterr().out
    line = [ln for ln in out.splitlines() if "unfinished" in ln]
    assert len(line) == 1 and line[0].rstrip().endswith(": 1")      # lists the run id
    assert r.unfinished == ["1"] and not r.runs.set_index("run").loc["1", "finished"]
    assert not r.trials.loc[r.trials["run"] == "1", "finished"].any()
    t = tables.final_reward_table(r)
    cell = t[(t["object"] == "sphere_small") & (t["cpg"] == "S")].iloc[0]
    assert cell["n"] == 1 and cell["n_unfinished"] == 1 and cell["seeds"] == "0"
    finished_only = r.runs.set_index("run").loc["0", "final_reward"]   # seed 0 alone
    assert cell["mean"] == pytest.approx(finished_only) and np.isnan(cell["std"])


def test_bad_inputs(tmp_path, capsys):
    syn.write_run(tmp_path / "ok", n_trials=40)
    syn.write_run(tmp_path / "corrupt", n_trials=40)
    (tmp_path / "corrupt" / "trials.parquet").write_bytes(b"not a parquet file")
    syn.write_run(tmp_path / "missing", n_trials=40)
    (tmp_path / "missing" / "trials.parquet").unlink()
    r = analysis.load_runs(tmp_path)
    out = capsys.readouterr().out.splitlines()
    assert r.runs["path"].tolist() == [str(tmp_path / "ok")]
    bad = [ln for ln in out if "skipped run folder" in ln]
    assert len(bad) == 2
    assert any(str(tmp_path / "corrupt") in ln and "corrupt" in ln for ln in bad)
    assert any(str(tmp_path / "missing") in ln and "trials.parquet missing" in ln for ln in bad)
    assert {Path(p).name for p, _ in r.skipped} == {"corrupt", "missing"}
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(analysis.NoRunsError, match="empty"):
        analysis.load_runs(empty, quiet=True)


@pytest.mark.slow
def test_cli_no_runs_exits_nonzero(tmp_path):
    p = subprocess.run([sys.executable, "-m", "analysis", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode != 0
    lines = [ln for ln in (p.stdout + p.stderr).splitlines() if ln.strip()]
    assert len(lines) == 1 and str(tmp_path) in lines[0] and "no run" in lines[0]


# --- reward curves ----------------------------------------------------------------------------

def test_reward_curves_data_and_panels(grid_runs):
    d = rewards.reward_curve_data(grid_runs, "icub", window=10, band="std")
    assert set(zip(d["size"], d["shape"])) == {(s, sh) for s in SIZE_M for sh in syn.SHAPES}
    assert set(d["cpg"]) == {"S", "M", "C", "H"}
    # one point by hand: small cube, CPG-H, trial 50: mean ± std over seeds of the moving average
    runs = grid_runs.runs
    ids = runs[(runs["object"] == "cube_small") & (runs["cpg"] == "H")]["run"]
    vals = [moving_average(grid_runs.trials.loc[grid_runs.trials["run"] == i, "reward"].to_numpy(), 10)[50]
            for i in ids]
    e = d[(d["object"] == "cube_small") & (d["cpg"] == "H") & (d["trial"] == 50)].iloc[0]
    assert e["mean"] == pytest.approx(np.mean(vals)) and e["n_seeds"] == 2
    assert e["hi"] - e["mean"] == pytest.approx(np.std(vals, ddof=1))
    mm = rewards.reward_curve_data(grid_runs, "icub", window=10, band="minmax")
    e = mm[(mm["object"] == "cube_small") & (mm["cpg"] == "H") & (mm["trial"] == 50)].iloc[0]
    assert (e["lo"], e["hi"]) == pytest.approx((min(vals), max(vals)))

    fig = rewards.plot_reward_curves(d, "icub", 10, "std", runs)
    axes = fig.axes
    assert len(axes) == 9
    assert [a.get_title() for a in axes[:3]] == ["small sphere", "small cylinder", "small cube"]
    assert axes[8].get_title() == "large cube"
    for a in axes:
        assert [ln.get_label() for ln in a.get_lines()] == ["CPG-S", "CPG-M", "CPG-C", "CPG-H"]
    assert [a.get_xlabel() for a in axes[6:]] == ["trial"] * 3
    assert [axes[i].get_ylabel() for i in (0, 3, 6)] == ["reward (rad)"] * 3
    # the H line of the small-cube panel draws exactly the data's mean
    y = axes[2].get_lines()[3].get_ydata()
    assert np.allclose(y, d[(d["object"] == "cube_small") & (d["cpg"] == "H")]["mean"])


def test_reward_curves_empty_panels_for_missing_objects(small):
    r = analysis.load_runs(small / "dlr", quiet=True)
    d = rewards.reward_curve_data(r, "dlr", 5)
    fig = rewards.plot_reward_curves(d, "dlr", 5, runs_df=r.runs)
    assert len(fig.axes) == 9
    assert [len(a.get_lines()) for a in fig.axes] == [2, 0, 0] * 3     # spheres only, C and H


# --- final-reward tables ------------------------------------------------------------------------

def test_final_reward_table_best_and_paper(grid_runs, tmp_path):
    t = tables.final_reward_table(grid_runs)
    assert len(t) == 36 and set(t["hand"]) == {"icub"}
    for obj, g in t.groupby("object"):
        assert g["best"].sum() == 1 and g.loc[g["best"], "mean"].iloc[0] == g["mean"].max()
        assert g["paper_best"].sum() == 1
    e = t[(t["object"] == "sphere_small") & (t["cpg"] == "H")].iloc[0]
    assert e["paper"] == 5.68 and e["paper_best"]
    fin = grid_runs.runs[(grid_runs.runs["object"] == "sphere_small") & (grid_runs.runs["cpg"] == "H")]
    assert e["mean"] == pytest.approx(fin["final_reward"].mean())
    assert e["std"] == pytest.approx(fin["final_reward"].std(ddof=1)) and e["n"] == 2
    md = tables.to_markdown(t)
    assert "| object | CPG-S | CPG-M | CPG-C | CPG-H |" in md
    rows = [ln for ln in md.splitlines() if ln.startswith("| ") and "object" not in ln]
    assert len(rows) == 9 and all(ln.count("**") == 2 for ln in rows)   # one bold best per object
    assert "paper 5.68*" in md and "Table 3" in md
    csv, mdf, *_scale = tables.write_tables(t, tmp_path)
    back = pd.read_csv(csv)
    assert list(back.columns) == tables.COLUMNS and len(back) == 36

    fig = plot_final_reward_heatmap(t, "icub")
    ax = fig.axes[0]
    boxes = [p for p in ax.patches if p.get_label() == "best"]
    assert len(boxes) == 9
    objs = list(dict.fromkeys(t["object"]))
    cpgs = ["S", "M", "C", "H"]
    want = {(cpgs.index(c) - 0.5, objs.index(o) - 0.5) for o, c in t.loc[t["best"], ["object", "cpg"]].values}
    assert {tuple(np.round(b.get_xy(), 6)) for b in boxes} == want
    assert [x.get_text() for x in ax.get_xticklabels()] == ["CPG-S", "CPG-M", "CPG-C", "CPG-H"]
    assert ax.get_yticklabels()[0].get_text() == "small sphere"
    assert sum("paper 5.68" in x.get_text() for x in ax.texts) == 1


def test_reward_scale_is_ours_over_the_papers_per_hand_and_level(grid_runs, tmp_path):
    t = tables.final_reward_table(grid_runs)
    t = t.assign(mean=3.0 * t["paper"])
    rad = t.assign(reward_unit="rad", mean=3.0 * 2 * np.pi * t["paper"])
    # on one object of the rad level our CPG-S ends far above the rest: our best is another CPG than the paper's
    odd = (rad["object"] == "cube_large") & (rad["cpg"] == "S")
    rad.loc[odd, "mean"] = 100.0
    both = pd.concat([t, rad], ignore_index=True)
    both["best"] = both["mean"] == both.groupby(["object", "reward_unit"])["mean"].transform("max")
    scale = tables.reward_scale(both).set_index("reward_unit")
    assert list(scale["cells"]) == [36, 36] and list(scale["objects"]) == [9, 9]
    assert scale.loc["turn", "median_ratio"] == pytest.approx(3.0)
    assert scale.loc["turn", ["best_min", "best_median", "best_max"]].tolist() == pytest.approx([3.0] * 3)
    paper_best = t[(t["object"] == "cube_large") & t["paper_best"]]["paper"].iloc[0]
    assert scale.loc["rad", "best_max"] == pytest.approx(100.0 / paper_best)
    assert scale.loc["rad", "best_median"] == pytest.approx(6 * np.pi)
    md = tables.scale_markdown(tables.reward_scale(both))
    assert "| iCub | reward in turn | 36 | 3.00 | 9 | 3.00 (3.00–3.00) |" in md
    names = [p.name for p in tables.write_tables(both, tmp_path)]
    assert names == ["final_reward.csv", "final_reward.md", "reward_scale.csv", "reward_scale.md"]


def test_paper_values_copied_into_project():
    f = paper_values.final_rewards()
    assert len(f) == 72 and set(f["hand"]) == {"icub", "dlr"} and set(f["cpg"]) == {"S", "M", "C", "H"}
    t5 = paper_values.table5()
    assert len(t5) == 18 and list(t5.columns[2:]) == ["sphere_small", "sphere_medium", "sphere_large"]
    for p in (ROOT / "analysis").rglob("*.py"):                    # never ../shared at run time
        text = p.read_text()
        assert "../shared" not in text and "/work/shared" not in text and "shared/paper" not in text, p


# --- rollout figures --------------------------------------------------------------------------

def test_contacts(grid_runs):
    d = rollouts.contact_data(grid_runs, "icub", "sphere_medium")
    assert set(d["cpg"]) == {"S", "M", "C", "H"} and set(d["contact"]) <= {0, 1, 2, 3}
    assert (d.groupby("cpg").size() == 300).all() and (d["rollout_trial"] == N_TRIALS - 1).all()
    run = d[d["cpg"] == "M"]["run"].iloc[0]
    assert np.array_equal(d[d["cpg"] == "M"]["contact"], grid_runs.rollout(run)["contact"])
    fig = rollouts.plot_contacts(d, "icub")
    assert len(fig.axes) == 4
    for a, cpg in zip(fig.axes, ["S", "M", "C", "H"]):
        assert [x.get_text() for x in a.get_yticklabels()] == ["none", "index", "thumb", "both"]
        assert a.get_title(loc="left").startswith(f"CPG-{cpg}")
    assert fig.axes[-1].get_xlabel() == "time (s)"


def test_pick_median_seed_and_unfinished_avoided(grid_runs):
    d = rollouts.contact_data(grid_runs, "icub", "sphere_small")
    assert d[d["cpg"] == "S"]["run"].iloc[0] == "0"              # seed 1 ('1') is unfinished
    best = rollouts.contact_data(grid_runs, "icub", "cube_large", pick="best")
    r = grid_runs.runs
    for cpg, g in best.groupby("cpg"):
        c = r[(r["object"] == "cube_large") & (r["cpg"] == cpg)]
        assert g["run"].iloc[0] == c.loc[c["final_reward"].idxmax(), "run"]
    seed1 = rollouts.contact_data(grid_runs, "icub", "cube_large", pick=1)
    assert set(seed1["seed"]) == {1}


def test_fingertips(grid_runs):
    from matplotlib.patches import Circle, Rectangle

    for obj, patch, dim in (("sphere_large", Circle, 0.036), ("cube_small", Rectangle, 0.028)):
        d = rollouts.fingertip_data(grid_runs, "icub", obj)
        assert set(d["finger"]) == {"index", "thumb"} and set(d["cpg"]) == {"S", "M", "C", "H"}
        run = d["run"].iloc[0]
        ro = grid_runs.rollout(run)
        thumb = d[(d["run"] == run) & (d["finger"] == "thumb")]
        assert np.allclose(thumb[["x", "y", "z"]].to_numpy(),
                           ro[["tip.thumb.x", "tip.thumb.y", "tip.thumb.z"]].to_numpy())
        fig = rollouts.plot_fingertips(d, "icub")
        assert len(fig.axes) == 8
        top, bottom = fig.axes[0::2], fig.axes[1::2]
        assert all(a.name == "3d" for a in top) and all(a.name == "rectilinear" for a in bottom)
        for a in fig.axes:
            labels = [ln.get_label() for ln in a.get_lines()]
            assert "index" in labels and "thumb" in labels
        for a in bottom:
            assert (a.get_xlabel(), a.get_ylabel()) == ("x (m)", "y (m)")
            obj_patch = [p for p in a.patches if p.get_label() == "object"]
            assert len(obj_patch) == 1 and isinstance(obj_patch[0], patch)
            if patch is Circle:
                assert obj_patch[0].get_radius() == pytest.approx(dim)
            else:
                assert obj_patch[0].get_width() == pytest.approx(dim)
                assert obj_patch[0].get_xy() == pytest.approx((-dim / 2, -dim / 2))


def test_joints(grid_runs):
    d = rollouts.joint_data(grid_runs, "icub", "cylinder_small")
    assert set(d["slot"]) == {"FE_I", "AA_I", "FE_T", "ROT_T"}
    assert set(d.loc[d["slot"] == "ROT_T", "label"]) == {"ROT_T (O_T)"}     # iCub: active opposition
    run = d["run"].iloc[0]
    ro = grid_runs.rollout(run)
    e = d[(d["run"] == run) & (d["slot"] == "FE_T")]
    assert np.allclose(e["q_des"], np.degrees(ro["q_des.FE_T"])) and np.allclose(e["q"], np.degrees(ro["q.FE_T"]))
    fig = rollouts.plot_joints(d, "icub")
    assert len(fig.axes) == 16
    for a in fig.axes:
        assert [ln.get_label() for ln in a.get_lines()] == ["desired", "real"]
    assert [fig.axes[i * 4].get_ylabel() for i in range(4)] == [
        "FE_I (deg)", "AA_I (deg)", "FE_T (deg)", "ROT_T (O_T) (deg)"]
    assert [a.get_title()[:5] for a in fig.axes[:4]] == ["CPG-S", "CPG-M", "CPG-C", "CPG-H"]


def test_gates(grid_runs):
    d = gates.gate_data(grid_runs, "icub", "sphere_small", window=10)
    assert set(d["cpg"]) == {"H"} and set(d["seed"]) == {0, 1} and set(d["gate"]) == {"C", "M", "S"}
    run = d[d["seed"] == 1]["run"].iloc[0]
    raw = grid_runs.trials.loc[grid_runs.trials["run"] == run, "gate.M"].to_numpy()
    assert np.allclose(d[(d["run"] == run) & (d["gate"] == "M")]["value"], moving_average(raw, 10))
    fig = gates.plot_gates(d, "icub", 10)
    assert len(fig.axes) == 4                        # a gate panel per seed + its reward below
    for a, seed in zip(fig.axes[:2], (0, 1)):
        assert a.get_title() == f"seed {seed}"
        assert [ln.get_label() for ln in a.get_lines()] == ["gate C", "gate M", "gate S"]
    assert fig.axes[0].get_ylabel() == "gate activation" and fig.axes[2].get_xlabel() == "trial"
    assert gates.gate_data(grid_runs, "icub", "no_such_object").empty


def test_out_vector_beside_table5(small):
    r = analysis.load_runs(small, quiet=True)
    d = rollouts.out_vector_data(r)
    assert d.attrs["hand"] == "dlr" and d.attrs["cpg"] == "H"
    paper = d[d["source"] == "paper"]
    t5 = paper_values.table5()
    assert np.allclose(paper[paper["object"] == "sphere_small"]["value"], t5["sphere_small"])
    run = d[d["source"] == "run"]
    assert set(run["object"]) == {"sphere_small", "sphere_medium", "sphere_large"}
    for obj, g in run.groupby("object"):
        v = g["value"].to_numpy()
        assert len(v) == round(1 / (5.5 * 0.01))                 # one period at ν = 5.5 Hz: 18.2 samples
        assert v[0] == pytest.approx(v.max()) and v.min() < 0.5 * v.max()
        imin = int(np.argmin(v))
        assert (g["phase"].iloc[:imin + 1] == "approach").all() and (g["phase"].iloc[imin + 1:] == "away").all()
        ro = r.rollout(g["run"].iloc[0])["out.FE_I"].to_numpy()
        start = next(i for i in range(100, 300 - len(v)) if np.allclose(ro[i:i + len(v)], v))
        assert start >= 100
    wide = rollouts.out_vector_wide(d)
    assert {"paper.sphere_small", "run.sphere_small", "paper.phase", "run.phase"} <= set(wide.columns)
    fig = rollouts.plot_out_vector(d)
    assert len(fig.axes) == 2 and [len(a.get_lines()) for a in fig.axes] == [3, 3]
    assert "Table 5" in fig.axes[0].get_title() and fig.axes[0].get_ylabel() == "out (normalised)"


def test_rhythm_of_a_known_oscillation():
    t = np.arange(150) * 0.01
    centre, amplitude, freq = measures.rhythm(0.6 + 0.2 * np.sin(2 * np.pi * 3.7 * t + 0.4), t)
    assert centre == pytest.approx(0.6, abs=0.01) and amplitude == pytest.approx(0.2, abs=0.002)
    assert freq == pytest.approx(3.7, rel=0.005)
    c, a, f = measures.rhythm(np.full(150, 0.3), t)          # held still: a centre, no rhythm
    assert (c, a) == (pytest.approx(0.3), 0.0) and math.isnan(f)


def test_mean_upcrossings_of_a_known_sine():
    """sin(2π(k − 3.2)/25) rises through its mean (0) at k = 3.2 + 25m; the times scale with t."""
    k = np.arange(200)
    x = 0.5 + 0.3 * np.sin(2 * np.pi * (k - 3.2) / 25)
    up, tc = measures.mean_upcrossings(x)
    assert up.tolist() == [3, 28, 53, 78, 103, 128, 153, 178]
    assert np.allclose(tc, 3.2 + 25 * np.arange(8), atol=0.01)
    _, tt = measures.mean_upcrossings(x, k * 0.01)
    assert np.allclose(tt, tc * 0.01)
    assert measures.mean_upcrossings(np.full(50, 0.3))[0].size == 0


def periodic_out(period: float, kind: str, phase: float, n: int = 300) -> np.ndarray:
    """An out vector of known period (in samples): a sine; a sine clipped at 1 for a third of the
    period (0.75 + 0.5 sin, above 1 where sin > 1/2); the same with a small bump (0.15 high) at
    the bottom of each cycle, below the signal's mean, so it adds no crossing of it."""
    th = 2 * np.pi * np.arange(n) / period + phase
    if kind == "sine":
        return 0.5 + 0.4 * np.sin(th)
    x = 0.75 + 0.5 * np.sin(th)
    if kind == "clipped + bump":
        x = x + 0.15 * np.exp(-(np.angle(np.exp(1j * (th - 1.5 * np.pi))) / 0.5) ** 2)
    return np.clip(x, 0, 1)


def old_peak_to_peak(out, skip=100):
    """The reading Table 5 must not use (a counter-example only): from a local peak to the next local
    peak at least 4 samples on."""
    y = np.asarray(out, dtype=float)[skip:]
    peaks = [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1]]
    return next(y[a:b] for a, b in zip(peaks, peaks[1:]) if b - a >= 4)


PERIODS = (18, 25, 37.3)
PHASES = np.linspace(0, 2 * np.pi, 12, endpoint=False)


@pytest.mark.parametrize("kind", ["sine", "clipped", "clipped + bump"])
@pytest.mark.parametrize("period", PERIODS)
def test_one_swing_is_one_period_from_a_peak(period, kind):
    """Over 12 phases: the period from the mean's crossings is within 0.01 sample (linear interpolation
    of a smooth crossing; the clip and the bump add none), so the swing is round(period) samples —
    the period itself when whole, and 0.3 short of 37.3, the nearest a whole number of samples comes.
    It starts at the peak after the transient: a clipped swing at the plateau's first sample."""
    for phase in PHASES:
        x = periodic_out(period, kind, phase)
        assert measures.period_samples(x) == pytest.approx(period, abs=0.01)
        seg, start, imin = measures.one_swing(x)
        assert len(seg) == round(period) and abs(len(seg) - period) <= 0.5
        assert start >= 100 and np.array_equal(seg, x[start:start + len(seg)])
        assert seg[0] == seg.max() and x[start - 1] < seg[0] and imin == int(np.argmin(seg))
        if kind != "sine":
            assert seg[0] == 1.0 and (seg == 1.0).sum() == pytest.approx(period / 3, abs=1)


@pytest.mark.parametrize("period", PERIODS)
def test_peak_to_next_peak_reads_a_fragment_of_the_bumped_swing(period):
    """The counter-example: the bump is a local peak, so peak to next peak reads part of a cycle — on
    every phase more than 3 samples off the period — where one_swing reads the period."""
    for phase in PHASES:
        x = periodic_out(period, "clipped + bump", phase)
        assert abs(len(old_peak_to_peak(x)) - period) > 3
        assert len(measures.one_swing(x)[0]) == round(period)


def test_one_swing_without_a_rhythm():
    """Held still, no period: the paper's 18 samples from the transient's end; short input: no error."""
    assert math.isnan(measures.period_samples(np.full(300, 0.4)))
    seg, start, imin = measures.one_swing(np.full(300, 0.4))
    assert (len(seg), start, imin) == (18, 100, 0)
    seg, start, _ = measures.one_swing(np.linspace(0, 1, 5))
    assert start == 2 and len(seg) == 3


def test_joint_rhythm_reads_the_settled_second_half(tmp_path):
    """The synthetic out is r(c + cos 2πνt) with r, c rising to 0.43, 1.27 (time constant 15 steps)
    and ν = 5.5 Hz: on the rollout's second half, centre 0.43·1.27, amplitude 0.43, 5.5 Hz."""
    syn.write_run(tmp_path / "0", "dlr", "sphere", "small", "C", 0, 40, rollout_trials=[39])
    syn.write_run(tmp_path / "1", "dlr", "sphere", "small", "H", 0, 40, rollout_trials=[39], finished=False)
    d = measures.joint_rhythm_data(analysis.load_runs(tmp_path, quiet=True))
    assert len(d) == 4 and set(d["cpg"]) == {"C"}                  # finished runs only, a row per slot
    assert set(d.loc[d["slot"] == "ROT_T", "label"]) == {"ROT_T (AA_T)"}
    assert np.allclose(d["centre"], 0.43 * 1.27, atol=0.01) and np.allclose(d["amplitude"], 0.43, atol=0.01)
    assert np.allclose(d["frequency_hz"], 5.5, rtol=0.01)
    whole = measures.joint_rhythm_data(analysis.load_runs(tmp_path, quiet=True), settled=1.0)
    assert (whole["centre"] < d["centre"]).all()                   # the start, still rising, pulls it down


def test_detail_figures_all_paper_none():
    from analysis.figures.common import DETAIL_KINDS, detail_figures
    runs_df = pd.DataFrame({"hand": ["icub", "icub", "dlr", "dlr"],
                            "object": ["sphere_large", "cube_small", "sphere_small", "sphere_large"],
                            "size": ["large", "small", "small", "large"],
                            "shape": ["sphere", "cube", "sphere", "sphere"]})
    every = detail_figures(runs_df, "icub", "all")
    assert [(k, o) for k, o, _ in every] == [(k, o) for o in ("cube_small", "sphere_large") for k in DETAIL_KINDS]
    assert dict(((k, o), n) for k, o, n in every)[("contacts", "sphere_large")] == (6,)
    assert detail_figures(runs_df, "dlr", "paper") == [
        ("contacts", "sphere_large", (11,)), ("fingertips", "sphere_large", (12,)),
        ("joints", "sphere_large", (13,)), ("gates", "sphere_small", (17, 18))]
    # the iCub's paper objects here: the large sphere's contacts (Fig 6) alone
    assert detail_figures(runs_df, "icub", "paper") == [("contacts", "sphere_large", (6,))]
    other = runs_df.assign(object=["cylinder_medium"] * 4, size="medium", shape="cylinder")
    assert detail_figures(other, "icub", "paper") == [(k, "cylinder_medium", ()) for k in DETAIL_KINDS]
    assert detail_figures(runs_df, "icub", "none") == []
    with pytest.raises(ValueError, match="details must be one of all, paper, none"):
        detail_figures(runs_df, "icub", "some")


@pytest.mark.slow
def test_draw_all_paper_figures_only(small, tmp_path):
    r = analysis.load_runs(small, quiet=True)
    with pytest.raises(ValueError, match="details must be one of"):
        analysis.draw_all(r, tmp_path / "bad", details="paper-only", quiet=True)
    assert not (tmp_path / "bad").exists()                          # refused before anything is written
    done = analysis.draw_all(r, tmp_path / "p", window=5, details="paper", formats=("png",), quiet=True)
    rollout_figures = {n for n in done if n.startswith(("contacts", "fingertips", "joints", "gates"))}
    # DLR: the large sphere's Figs 11–13 and the small sphere's gates (17–18); the iCub's single run
    # (large cube, CPG-C) is none of the paper's objects: its first object, every kind but gates (no H)
    assert rollout_figures == {"contacts_dlr_sphere_large", "fingertips_dlr_sphere_large", "joints_dlr_sphere_large",
                               "gates_dlr_sphere_small", "contacts_icub_cube_large", "fingertips_icub_cube_large",
                               "joints_icub_cube_large"}
    md = (tmp_path / "p" / "paper_figures.md").read_text().splitlines()
    assert md[0] == "| paper | what it shows | ours |" and len(md) == 2 + 14
    assert "| Fig 5 | iCub reward over 5000 trials, nine objects, four CPGs | reward_curves_icub.png |" in md
    assert any(line.startswith("| Fig 6 |") and line.endswith("| — |") for line in md)   # no iCub large sphere
    assert any(line.startswith("| Fig 18 |") and line.endswith("| gates_dlr_sphere_small.png |") for line in md)
    assert set(done["paper_figures"]["data"]["figure"]) == set(range(5, 19))


# --- draw_all, CLI ----------------------------------------------------------------------------

@pytest.mark.slow
def test_draw_all_writes_every_figure(small, tmp_path, capsys):
    r = analysis.load_runs(small, quiet=True)
    done = analysis.draw_all(r, tmp_path / "figs", window=5)
    names = set(done)
    assert {"final_reward_table", "final_reward_dlr", "final_reward_icub", "reward_curves_dlr",
            "reward_curves_icub", "contacts_dlr_sphere_small", "fingertips_dlr_sphere_large",
            "joints_icub_cube_large", "gates_dlr_sphere_medium", "out_vector"} <= names
    assert not any(n.startswith("gates_icub") for n in names)       # no H run for iCub
    for n, v in done.items():
        for f in v["files"]:
            assert f.is_file() and f.stat().st_size > 0, f
        if n.startswith(("reward_curves", "contacts", "fingertips", "joints", "gates")):
            assert {f.suffix for f in v["files"]} == {".png", ".pdf"}
            assert isinstance(v["data"], pd.DataFrame) and len(v["data"])
    assert (tmp_path / "figs" / "final_reward.md").read_text().startswith("### iCub")
    assert "wrote" in capsys.readouterr().out


@pytest.mark.slow
def test_cli_several_paths_into_out(small, tmp_path):
    out = tmp_path / "report"
    p = subprocess.run([sys.executable, "-m", "analysis", str(small / "dlr"), str(small / "single"),
                        "--out", str(out), "--no-details", "--window", "5",
                        "--band", "minmax", "--formats", "png"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert {f.name for f in out.iterdir()} == {
        "final_reward.csv", "final_reward.md", "reward_scale.csv", "reward_scale.md",
        "final_reward_dlr.png", "final_reward_icub.png",
        "reward_curves_dlr.png", "reward_curves_icub.png", "out_vector.csv", "out_vector.png",
        "learning_speed.csv", "learning_speed.md", "gate_mixtures.csv", "fallen_runs.csv", "claims.csv", "claims.md",
        "finger_use.csv", "joint_rhythm.csv", "paper_figures.md", "claims_over_seeds.csv", "claims_over_seeds.md",
        "claim_comparisons.csv", "table5.csv", "table5.md"}
    assert not (small / "dlr" / "figures").exists()


# --- the run to watch (the replay draws it: tests/test_replay.py) ----------------------------------

def test_one_run_to_watch_per_hand_named_with_its_replay_command(small, tmp_path, capsys):
    from analysis.report import _gif_run
    r = analysis.load_runs(small, quiet=True)
    analysis.draw_all(r, tmp_path / "f", details=False, formats=("png",))
    watch = [ln for ln in capsys.readouterr().out.splitlines() if "to watch" in ln]
    assert len(watch) == 2 and all("python -m cpg_lab.replay " in ln for ln in watch)
    assert str(small / "dlr") in watch[0] + watch[1] and not list((tmp_path / "f").glob("*.gif"))
    for hand in ("dlr", "icub"):
        run = _gif_run(r, hand)
        assert r.runs.set_index("run").loc[run, "hand"] == hand
    chosen = r.runs.set_index("run").loc[_gif_run(r, "dlr")]
    dlr = r.runs[(r.runs["hand"] == "dlr") & (r.runs["cpg"] == "H") & r.runs["finished"]]
    assert chosen["cpg"] == "H" and chosen["final_reward"] == dlr["final_reward"].max()


def test_a_cells_animated_run_is_its_best_cpgs_representative_seed(small):
    from analysis.selection import animated_run, pick_runs
    r = analysis.load_runs(small / "dlr", quiet=True)
    cell = r.runs[(r.runs["object"] == "sphere_large") & r.runs["finished"]]
    best = cell.groupby("cpg")["final_reward"].mean().idxmax()
    picked = pick_runs(r, "dlr", "sphere_large", "median")
    assert animated_run(r, "dlr", "sphere_large") == picked.loc[picked["cpg"] == best, "run"].iloc[0]
    assert animated_run(r, "dlr", "cube_small") is None                  # no such cell


# --- the notebook -----------------------------------------------------------------------------

@pytest.mark.slow
def test_notebook_executes_headless(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb_path = ROOT / "analysis" / "notebooks" / "paper_figures.ipynb"
    nb = nbformat.read(nb_path, as_version=4)
    assert "CPG_LAB_OUTPUTS" in nb.cells[1].source and "OUTPUTS =" in nb.cells[1].source
    small = tmp_path / "outputs"
    syn.write_sweep(small, hands=("dlr",), shapes=("sphere",), sizes=("small", "large"), cpgs=("C", "H"),
                    seeds=(0, 1), n_trials=60)
    monkeypatch.setenv("CPG_LAB_OUTPUTS", str(small))
    monkeypatch.setenv("CPG_LAB_FIGURES", str(tmp_path / "nbfigs"))
    monkeypatch.delenv("MPLBACKEND", raising=False)
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(nb_path.parent)}}).execute()
    images = sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    assert images == 7      # heat map, curves, contacts, fingertips, joints, gates, out vector
    assert (tmp_path / "nbfigs" / "final_reward.csv").is_file()
    assert (tmp_path / "nbfigs" / "reward_curves_dlr.pdf").is_file()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert str(small) in text
    shown = "".join(o.get("data", {}).get("text/markdown", "") for c in nb.cells if c.cell_type == "code"
                    for o in c.get("outputs", []))
    assert "| 3 | DLR/HIT II: CPG-C best on spheres and cylinders |" in shown     # the claims cell
    assert (tmp_path / "nbfigs" / "claims.md").is_file()


def test_paper_best_is_over_all_four_of_the_papers_cpgs(tmp_path):
    """Only S and M run: neither is marked as the paper's best where the paper's best is C."""
    syn.write_sweep(tmp_path, hands=("dlr",), shapes=("sphere",), sizes=("small",), cpgs=("S", "M"),
                    seeds=(0,), n_trials=20)
    t = tables.final_reward_table(analysis.load_runs(tmp_path, quiet=True))
    assert set(t["cpg"]) == {"S", "M"} and not t["paper_best"].any()


def test_downsampled_trials_keep_the_final_reward_and_the_evaluations():
    from analysis.downsample import downsample_trials
    from analysis.loading import final_reward, rows_for_window
    rng = np.random.default_rng(3)
    n = 5000
    t = pd.DataFrame({"trial": np.arange(n), "reward": rng.gamma(2.0, 3.0, n),
                      "reward_eval": np.where(np.arange(n) % 500 == 499, rng.normal(size=n), np.nan)})
    d = downsample_trials(t, 25)
    assert len(d) == 200 and (d["trials_in_row"] == 25).all() and d["trial"].tolist() == list(range(0, n, 25))
    exact = final_reward(t["reward"].to_numpy())                        # last 250 trials
    assert final_reward(d["reward"].to_numpy(), trials_in_row=d["trials_in_row"]) == pytest.approx(exact, rel=1e-12)
    evals = d["reward_eval"].dropna().to_numpy()                        # one evaluation per 20 rows
    assert evals == pytest.approx(t["reward_eval"].dropna().to_numpy()) and d["reward_eval"].isna().sum() == 190
    # binning binned rows is binning once; a ragged last bin is weighted by its trials
    assert downsample_trials(d, 4)["reward"].to_numpy() == pytest.approx(downsample_trials(t, 100)["reward"].to_numpy())
    r = downsample_trials(t.iloc[:4990], 30)
    assert r["trials_in_row"].iloc[-1] == 10 and r["trials_in_row"].sum() == 4990
    cut = final_reward(r["reward"].to_numpy(), trials_in_row=r["trials_in_row"])  # last 250 = 10 + 8×30 rows
    rows = r["reward"].to_numpy()
    assert cut == pytest.approx((rows[-1] * 10 + rows[-9:-1].sum() * 30) / 250, rel=1e-12)
    assert rows_for_window(d, 50) == 2 and rows_for_window(t, 50) == 50
    with pytest.raises(ValueError, match="every"):
        downsample_trials(t, 0)


def test_a_copys_parquet_reads_back_as_written_without_its_metadata(tmp_path):
    """The copy's writer drops pandas' and Arrow's schema copies and the page statistics: every column a
    run writes (float32 with NaN, int, bool, str) must still read back identical, and the file be smaller."""
    from analysis.downsample import _float32, write_small_parquet
    rng = np.random.default_rng(0)
    n = 300
    df = _float32(pd.DataFrame({"trial": np.arange(n, dtype=np.int64), "reward": rng.normal(size=n),
                                "reward_eval": np.where(np.arange(n) % 50 == 49, rng.normal(size=n), np.nan),
                                "evaluation": np.arange(n) % 50 == 49, "contact": rng.integers(0, 4, n),
                                "trial_object": np.where(np.arange(n) % 2 == 0, "sphere_small", "cube_large")}))
    write_small_parquet(df, tmp_path / "copy.parquet")
    back = pd.read_parquet(tmp_path / "copy.parquet")
    pd.testing.assert_frame_equal(back, df)
    df.to_parquet(tmp_path / "plain.parquet", index=False, compression="zstd")
    assert (tmp_path / "copy.parquet").stat().st_size < (tmp_path / "plain.parquet").stat().st_size
