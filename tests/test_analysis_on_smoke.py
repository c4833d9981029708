"""The analysis on real outputs: a smoke sweep made by run.py, plus an interrupted run."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import analysis
from conftest import ROOT

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them


def test_loads_every_run_and_flags_the_interrupted_one(smoke):
    runs = analysis.load_runs(smoke, quiet=True)
    assert len(runs.runs) == 9
    assert set(runs.runs["cpg"]) == {"S", "H"} and set(runs.runs["object"]) == {"sphere_small", "cube_large"}
    unfinished = runs.runs[~runs.runs["finished"]]
    assert list(unfinished["seed"]) == [2] and list(unfinished["object"]) == ["cube_large"]
    assert len(runs.trials) == 9 * 6 and set(runs.trials.groupby("run").size()) == {6}


def test_a_copy_of_a_run_under_another_sweep_is_counted_once(smoke, tmp_path):
    """The same config and seed run by another experiment (another folder, another experiment_name)
    gives the same numbers: loaded together, the copy is skipped and named, the means are unchanged."""
    other = tmp_path / "other_sweep" / "cpg=S,object=sphere_small,seed=0"
    shutil.copytree(smoke / "cpg=S,object=sphere_small,seed=0", other)
    ident = other / "run_config" / "identity.yaml"
    assert "experiment_name: smoke" in ident.read_text()
    ident.write_text(ident.read_text().replace("experiment_name: smoke", "experiment_name: other"))
    runs = analysis.load_runs([smoke, tmp_path / "other_sweep"], quiet=True)
    assert len(runs.runs) == 9 and [Path(d) for d, _why in runs.skipped] == [other]
    assert "same config and seed as" in runs.skipped[0][1]
    t = analysis.final_reward_table(runs).set_index(["object", "cpg"])
    assert t.loc[("sphere_small", "S"), "n"] == 2
    # another seed is another run, however alike the rest
    ident.write_text(ident.read_text().replace("seed: 0", "seed: 7"))
    assert len(analysis.load_runs([smoke, tmp_path / "other_sweep"], quiet=True).runs) == 10


def test_final_rewards_match_the_runs_and_skip_the_interrupted_one(smoke):
    runs = analysis.load_runs(smoke, quiet=True)
    table = analysis.final_reward_table(runs)
    assert set(table["hand"]) == {"icub"} and len(table) == 4
    for (obj, cpg), cell in table.set_index(["object", "cpg"]).iterrows():
        finals = [json.loads((smoke / f"cpg={cpg},object={obj},seed={s}" / "result.json").read_text())["final_reward"]
                  for s in (0, 1)]
        assert cell["mean"] == pytest.approx(np.mean(finals)) and cell["n"] == 2
        assert cell["std"] == pytest.approx(np.std(finals, ddof=1))
        assert np.isfinite(cell["paper"])
    for obj, g in table.groupby("object"):
        assert g["best"].sum() == 1


def test_draws_every_figure_from_real_outputs(smoke, tmp_path):
    runs = analysis.load_runs(smoke, quiet=True)
    done = analysis.draw_all(runs, tmp_path, window=2, quiet=True)
    for name in ("reward_curves_icub", "final_reward_icub", "contacts_icub_sphere_small",
                 "fingertips_icub_cube_large", "joints_icub_sphere_small", "gates_icub_sphere_small"):
        assert name in done, sorted(done)
        assert all(f.is_file() and f.stat().st_size > 0 for f in done[name]["files"])
    curves = done["reward_curves_icub"]["data"]
    assert set(curves["cpg"]) == {"S", "H"} and set(curves["object"]) == {"sphere_small", "cube_large"}
    joints = done["joints_icub_sphere_small"]["data"]
    rollout = pd.read_parquet(smoke / "cpg=H,object=sphere_small,seed=0" / "rollouts" / "trial_000005.parquet")
    assert len(rollout) == 60 and {"q_des.FE_I", "q.FE_I"} <= set(rollout.columns) and len(joints)
    gates = done["gates_icub_sphere_small"]["data"]
    assert set(gates["seed"]) == {0, 1}
    assert not [f for v in done.values() for f in v["files"] if f.suffix == ".gif"]   # the analysis draws none


def test_cli_reports_the_interrupted_run(smoke, tmp_path):
    res = subprocess.run([sys.executable, "-m", "analysis", str(smoke), "--out", str(tmp_path)],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "unfinished" in res.stdout and "seed=2" in res.stdout
    assert (tmp_path / "final_reward.md").is_file() and (tmp_path / "final_reward.csv").is_file()


def test_notebook_executes_on_real_outputs(smoke, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    path = ROOT / "analysis" / "notebooks" / "paper_figures.ipynb"
    nb = nbformat.read(path, as_version=4)
    monkeypatch.setenv("CPG_LAB_OUTPUTS", str(smoke))
    monkeypatch.setenv("CPG_LAB_FIGURES", str(tmp_path))
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    assert (tmp_path / "final_reward.csv").is_file() and (tmp_path / "reward_curves_icub.png").is_file()
    gifs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if "image/gif" in o.get("data", {})]
    assert len(gifs) == 1 and (tmp_path / "rollout_icub_sphere_small.gif").is_file()   # the paper's cell run here


def test_reference_copies_are_small_finished_and_read_like_runs(smoke, tmp_path):
    from analysis.downsample import downsample_runs
    ref = tmp_path / "ref"
    copied, unfinished = downsample_runs([smoke], ref, every=3)
    assert len(copied) == 8 and [d.name for d in unfinished] == ["cpg=H,object=cube_large,seed=2"]
    runs = analysis.load_runs(ref, quiet=True)
    assert len(runs.runs) == 8 and runs.runs["finished"].all() and set(runs.runs["n_trials"]) == {6}
    assert set(runs.trials.groupby("run").size()) == {2}          # 6 trials in rows of 3
    orig = analysis.load_runs(smoke, quiet=True).runs.set_index("run")
    for _, r in runs.runs.iterrows():
        src = smoke / Path(r["path"]).name
        assert Path(r["path"]) == ref / "smoke" / src.name
        assert r["result.final_reward"] == json.loads((src / "result.json").read_text())["final_reward"]
        t = pd.read_parquet(src / "trials.parquet")
        assert runs.trials.loc[runs.trials["run"] == r["run"], "reward"].tolist() == pytest.approx(
            [t["reward"][:3].mean(), t["reward"][3:].mean()])
        last = max((src / "rollouts").glob("*.parquet"))
        kept = list((Path(r["path"]) / "rollouts").glob("*.parquet"))
        assert [f.name for f in kept] == [last.name]
        copy, full = pd.read_parquet(kept[0]), pd.read_parquet(last)
        assert list(copy.columns) == list(full.columns)
        for c in full.columns:                  # lossless but for float32: every value, every column
            want = full[c].to_numpy()
            want = want.astype(np.float32) if want.dtype == np.float64 else want
            assert np.array_equal(copy[c].to_numpy(), want, equal_nan=want.dtype.kind == "f"), c
    assert len(orig) == 9
    done = analysis.draw_all(runs, tmp_path / "fig", window=3, quiet=True)
    assert {"reward_curves_icub", "contacts_icub_sphere_small", "gates_icub_sphere_small"} <= set(done)
    size = lambda p: sum(f.stat().st_size for f in p.rglob("*") if f.is_file())
    assert size(ref) < size(smoke) / 2


def test_downsample_cli_refuses_a_missing_folder(tmp_path):
    res = subprocess.run([sys.executable, "-m", "analysis.downsample", str(tmp_path / "nope"), "--to", str(tmp_path)],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "no such folder" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_a_sweep_skips_runs_restored_from_reference_copies(smoke, tmp_path):
    from analysis.downsample import downsample_runs, restore_runs
    ref, cwd = tmp_path / "ref", tmp_path / "fresh"
    downsample_runs([smoke], ref, every=3)
    (cwd / "outputs" / "multirun" / "smoke" / "cpg=S,object=sphere_small,seed=0").mkdir(parents=True)
    written = restore_runs(ref, cwd / "outputs" / "multirun")
    assert len(written) == 7                                   # 8 copies; an existing folder is not touched
    for w in written:       # a copy keeps run_config/'s config and overrides once, in .hydra/; restored, both
        assert not (ref / "smoke" / w.name / "run_config" / "config.yaml").exists()
        for name in ("config.yaml", "overrides.yaml", "identity.yaml"):
            assert (w / "run_config" / name).read_bytes() == (smoke / w.name / "run_config" / name).read_bytes()
    kept = {p: p.read_bytes() for w in written for p in (w / "result.json", w / "trials.parquet")}
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), "+experiment=smoke", "-m", "seed=0"],
                         cwd=cwd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    log = res.stdout + res.stderr
    assert log.count("is finished (result.json): skipped") == 3 and "another config" not in log
    assert all(p.read_bytes() == b for p, b in kept.items())
    computed = cwd / "outputs" / "multirun" / "smoke" / "cpg=S,object=sphere_small,seed=0"
    assert json.loads((computed / "result.json").read_text())["final_reward"] == \
        json.loads((smoke / computed.name / "result.json").read_text())["final_reward"]


def test_copying_again_leaves_copies_and_copies_of_copies_alone(smoke, tmp_path):
    from analysis.downsample import downsample_runs
    ref, again = tmp_path / "ref", tmp_path / "again"
    downsample_runs([smoke], ref, every=3)
    stamp = {p: p.stat().st_mtime_ns for p in ref.rglob("trials.parquet")}
    downsample_runs([smoke], ref, every=3)                      # the same runs: nothing rewritten
    assert {p: p.stat().st_mtime_ns for p in ref.rglob("trials.parquet")} == stamp
    downsample_runs([ref / "smoke"], again, every=3)            # copies are not binned twice
    a = analysis.load_runs(again, quiet=True)
    assert set(a.runs["n_trials"]) == {6} and set(a.trials.groupby("run").size()) == {2}


def _sweep(tmp_path, out, ref, *experiments, seeds="0"):
    env = {**os.environ, "PYTHON": sys.executable, "SEEDS": seeds, "OUTPUT_DIR": str(out), "JOBS": "2"}
    return subprocess.run(["bash", str(ROOT / "scripts" / "sweep.sh"), str(ref), *experiments],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)


def test_the_resumable_sweep_script_spans_machines(tmp_path):
    """scripts/sweep.sh on one "machine" fills REF; on a fresh one it restores REF and computes nothing."""
    ref = tmp_path / "ref"
    res = _sweep(tmp_path, tmp_path / "machine1", ref, "smoke", seeds="0 1")
    assert res.returncode == 0, res.stderr[-3000:]
    copies = sorted(p.name for p in (ref / "smoke").iterdir() if p.is_dir())
    assert len(copies) == 8 and {c.rsplit("=", 1)[1] for c in copies} == {"0", "1"}
    kept = {p: p.read_bytes() for p in (ref / "smoke").rglob("trials.parquet")}
    res = _sweep(tmp_path, tmp_path / "machine2", ref, "smoke", seeds="0 1")
    assert res.returncode == 0, res.stderr[-3000:]
    log = res.stdout + res.stderr
    assert log.count("is finished (result.json): skipped") == 8, log[-3000:]
    restored = tmp_path / "machine2" / "multirun" / "smoke"
    assert sorted(p.name for p in restored.iterdir() if p.is_dir()) == copies
    assert all(p.read_bytes() == b for p, b in kept.items())
    assert all((restored / p.parent.name / "trials.parquet").read_bytes() == b for p, b in kept.items())


def test_the_sweep_script_names_an_unknown_experiment(tmp_path):
    res = _sweep(tmp_path, tmp_path / "out", tmp_path / "ref", "smok")
    assert res.returncode == 2 and "no experiment 'smok'" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_the_sweep_script_lists_runs_that_stopped_and_goes_on(tmp_path):
    """A run that stopped (its failed.txt, as run.py writes it when the physics diverged; planted here
    beside the smoke sweep's runs) is named in one line; the sweep's runs still finish; exit 1."""
    stopped = tmp_path / "out" / "multirun" / "smoke" / "stopped_run"
    stopped.mkdir(parents=True)
    (stopped / "failed.txt").write_text("trial 3: physics diverged at step 7: FE_I pushed 10.3° past its range\n")
    res = _sweep(tmp_path, tmp_path / "out", tmp_path / "ref", "smoke")
    assert res.returncode == 1, res.stderr[-3000:]
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("sweep:")]
    assert lines == [f"sweep: {stopped} stopped: trial 3: physics diverged at step 7: FE_I pushed 10.3° past its range"]
    assert len(list((tmp_path / "ref" / "smoke").iterdir())) == 4     # the 4 smoke runs of seed 0 finished


def test_reference_copies_and_a_runs_own_trials_load_together(smoke, tmp_path):
    """A grid's reference copies beside a new sweep's runs (e.g. learners vs the paper grid's actor-critic)."""
    from analysis.downsample import downsample_runs
    ref = tmp_path / "ref"
    downsample_runs([smoke / "cpg=S,object=sphere_small,seed=0"], ref, every=3)
    mixed = analysis.load_runs([ref, smoke / "cpg=H,object=sphere_small,seed=0"], quiet=True)
    assert set(mixed.trials.groupby("run")["trials_in_row"].sum()) == {6}
    alone = pd.concat([analysis.load_runs(p, quiet=True).runs for p in (ref, smoke / "cpg=H,object=sphere_small,seed=0")])
    assert sorted(mixed.runs["final_reward"]) == pytest.approx(sorted(alone["final_reward"]))
    done = analysis.draw_all(mixed, tmp_path / "fig", window=3, quiet=True, details=False)
    assert "reward_curves_icub" in done
