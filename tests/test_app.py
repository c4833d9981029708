"""The Hydra app with the real Hydra, in real subprocesses."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from conftest import CONF, ROOT, compose_config

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them

RUN = [sys.executable, str(ROOT / "run.py")]
FAST = ["task.steps=60", "checkpoint_every=5"]


def run(args, cwd, check=True, **kw):
    res = subprocess.run(RUN + list(args), cwd=cwd, capture_output=True, text=True, timeout=600, **kw)
    if check and res.returncode != 0:
        raise AssertionError(f"run.py {' '.join(args)} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return res


def run_dirs(cwd: Path, kind="multirun"):
    return sorted(p.parent for p in (cwd / "outputs" / kind).rglob("result.json"))


def trials(folder: Path) -> pd.DataFrame:
    return pd.read_parquet(folder / "trials.parquet")


# -- composition --------------------------------------------------------------------------------
def group_options(group):
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


@pytest.mark.parametrize("group", ["hand", "object", "cpg", "learner", "controller", "paths"])
def test_every_option_of_every_group_composes(group):
    options = group_options(group)
    assert options
    for option in options:
        cfg = compose_config([f"{group}={option}"])
        assert cfg[group] is not None


@pytest.mark.parametrize("experiment", group_options("experiment"))
def test_every_experiment_composes(experiment):
    cfg = compose_config([f"+experiment={experiment}"])
    assert cfg.experiment_name == experiment


def test_paper_grids_cover_tables_3_and_4():
    from hydra import compose, initialize_config_dir
    for hand in ("icub", "dlr"):
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            cfg = compose("config", overrides=[f"+experiment=paper_{hand}"], return_hydra_config=True)
        params = cfg.hydra.sweeper.params
        assert len(params.object.split(",")) == 9 and params.cpg == "S,M,C,H" and len(params.seed.split(",")) >= 3
        assert cfg.hand.name == hand and cfg.trials == 5000


# -- runs -----------------------------------------------------------------------------------------
def test_the_readme_sweep_runs_as_written(tmp_path):
    run(["hand=dlr", "object=cube_large", "cpg=H", "-m", "seed=0,1,2", "trials=20"], tmp_path)
    folders = run_dirs(tmp_path)
    assert len(folders) == 3
    for folder in folders:
        result = json.loads((folder / "result.json").read_text())
        assert result["hand"] == "dlr" and result["cpg"] == "H" and result["trials"] == 20
        t = trials(folder)
        assert list(t.trial) == list(range(20)) and t.reward.notna().all() and (t.reward >= 0).all()
        assert {"gate.C", "gate.M", "gate.S", "C.nu", "contact.both", "td", "noise"} <= set(t.columns)
        rollouts = sorted((folder / "rollouts").glob("*.parquet"))
        assert [r.name for r in rollouts] == ["trial_000000.parquet", "trial_000019.parquet"]
        steps = pd.read_parquet(rollouts[-1])
        assert len(steps) == 300 and {"q_des.FE_I", "q.ROT_T", "tip.thumb.z", "contact", "object_angle"} <= set(steps)
        assert (folder / ".hydra" / "config.yaml").is_file() and (folder / "run.log").is_file()
    assert len({json.loads((f / "result.json").read_text())["seed"] for f in folders}) == 3


def test_same_config_and_seed_give_identical_trials(tmp_path):
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        run(["trials=8", "cpg=C", *FAST], tmp_path / name)
    a, b = (run_dirs(tmp_path / n, "runs")[0] for n in ("a", "b"))
    pd.testing.assert_frame_equal(trials(a), trials(b), check_exact=True)
    (tmp_path / "c").mkdir()
    run(["trials=8", "cpg=C", "seed=1", *FAST], tmp_path / "c")
    assert not trials(run_dirs(tmp_path / "c", "runs")[0]).reward.equals(trials(a).reward)


@pytest.mark.parametrize("launcher", ["joblib", "submitit_local"])
def test_parallel_launchers_match_the_basic_one(tmp_path, launcher):
    # jobs of a few seconds: long against the jitter of starting two processes on a loaded machine
    args = ["cpg=S", "-m", "seed=0,1", "trials=80", *FAST]
    (tmp_path / "basic").mkdir()
    (tmp_path / launcher).mkdir()
    run(args, tmp_path / "basic")
    run([*args, f"hydra/launcher={launcher}"], tmp_path / launcher)
    basic, other = run_dirs(tmp_path / "basic"), run_dirs(tmp_path / launcher)
    assert [f.name for f in basic] == [f.name for f in other] and len(basic) == 2
    for a, b in zip(basic, other):
        pd.testing.assert_frame_equal(trials(a), trials(b), check_exact=True)
    results = [json.loads((f / "result.json").read_text()) for f in other]
    assert len({r["pid"] for r in results}) == 2  # each job in a process of its own
    (s0, e0), (s1, e1) = [(r["started_at"], r["finished_at"]) for r in results]
    assert s0 < e1 and s1 < e0, "the two jobs did not overlap in time"


@pytest.mark.parametrize("launcher", ["basic", "joblib"])
def test_a_diverged_run_does_not_stop_its_sweep(tmp_path, launcher):
    """physics.pybullet.substeps.icub=1 diverges at trial 0 (the iCub needs 4): that job leaves its one line in stderr and
    in failed.txt; the sweep's other job still runs to the end; a single diverged run exits 2."""
    args = ["-m", "physics.pybullet.substeps.icub=1,4", "trials=3", *FAST] + ([f"hydra/launcher={launcher}"]
                                                            if launcher != "basic" else [])
    res = run(args, tmp_path)
    assert res.stderr.count("error: trial 0: physics diverged at step") == 1, res.stderr[-2000:]
    sweep = tmp_path / "outputs" / "multirun" / "default"
    bad, good = (sweep / f"checkpoint_every=5,physics.pybullet.substeps.icub={n},task.steps=60,trials=3" for n in (1, 4))
    assert (bad / "failed.txt").read_text().startswith("trial 0: physics diverged at step")
    assert not (bad / "result.json").exists()
    assert json.loads((good / "result.json").read_text())["trials"] == 3 and not (good / "failed.txt").exists()
    single = run(["physics.pybullet.substeps.icub=1", "trials=3", *FAST], tmp_path, check=False)
    assert single.returncode == 2 and "error: trial 0: physics diverged" in single.stderr


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path):
    args = ["trials=40", "checkpoint_every=10", "task.steps=100", "cpg=M"]
    (tmp_path / "whole").mkdir()
    (tmp_path / "killed").mkdir()
    run(args, tmp_path / "whole")
    proc = subprocess.Popen(RUN + args, cwd=tmp_path / "killed", stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while not list((tmp_path / "killed").rglob("checkpoint.npz")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not list((tmp_path / "killed").rglob("result.json")), "the run finished before it was killed"
    res = run(args, tmp_path / "killed")
    assert "resuming" in res.stderr + res.stdout
    whole, killed = run_dirs(tmp_path / "whole", "runs")[0], run_dirs(tmp_path / "killed", "runs")[0]
    pd.testing.assert_frame_equal(trials(whole), trials(killed), check_exact=True)
    for name in ("trial_000000.parquet", "trial_000039.parquet"):
        pd.testing.assert_frame_equal(pd.read_parquet(whole / "rollouts" / name),
                                      pd.read_parquet(killed / "rollouts" / name), check_exact=True)


def test_a_finished_run_is_skipped_and_overwritten_only_on_request(tmp_path):
    run(["trials=3", *FAST], tmp_path)
    folder = run_dirs(tmp_path, "runs")[0]
    before = (folder / "result.json").read_bytes()
    stamp = (folder / "result.json").stat().st_mtime_ns
    res = run(["trials=3", *FAST], tmp_path)
    assert "skipped" in res.stderr + res.stdout
    assert (folder / "result.json").read_bytes() == before and (folder / "result.json").stat().st_mtime_ns == stamp
    run(["trials=3", *FAST, "overwrite=true"], tmp_path)
    assert (folder / "result.json").stat().st_mtime_ns != stamp


# -- bad input --------------------------------------------------------------------------------------
@pytest.fixture
def finished(tmp_path):
    """A finished run in tmp_path that no bad command may touch."""
    run(["trials=2", *FAST], tmp_path)
    folder = run_dirs(tmp_path, "runs")[0]
    snapshot = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.rglob("*") if p.is_file()}
    yield tmp_path
    after = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.rglob("*") if p.is_file()}
    assert after == snapshot, "a bad command touched a finished run"


@pytest.mark.parametrize("args, needles", [
    (["hand=dlrr"], ["Could not find 'hand/dlrr'", "dlr", "icub"]),
    (["object=teapot"], ["Could not find 'object/teapot'", "sphere_small", "cube_large"]),
    (["cpg=X"], ["Could not find 'cpg/X'", "H"]),
    (["object.size=-1"], ["error: object.size=-1"]),
    (["trials=0"], ["error: trials=0: must be ≥ 1"]),
    (["no_such_key=1"], ["error: no_such_key: no such key (allowed here: hand, object,"]),
    (["hand.no_such_key=1"], ["error: hand.no_such_key: no such key (allowed here: name, urdf,"]),
    (["+learner.eta_actr=0.5"], ["error: learner.eta_actr: no such key (allowed here: name, seed_offset, input, eta_actor,"]),
    (["object.size=big"], ["object.size", "could not be converted"]),
    (["learner.eta_actor=0"], ["error: learner.eta_actor"]),
    (["physics.pybullet.substeps.icub=1", "controller.armature_factor=1", "controller.gain_scale=1.0"],
     ["error: trial 0: physics diverged at step 0: ", "rad/s > controller.max_joint_velocity",
      "raise physics.pybullet.substeps.icub, now 1"]),
])
def test_bad_input_is_one_clear_error(finished, args, needles):
    res = run([*args, *FAST], finished, check=False)
    assert res.returncode != 0
    for needle in needles:
        assert needle in res.stderr, res.stderr[-2000:]
    assert "Traceback" not in res.stderr


def test_unwritable_outputs_folder(finished):
    blocker = finished / "a_file"
    blocker.write_text("")
    for extra in ([], ["-m", "seed=0,1"]):
        res = run([f"paths.output_dir={blocker}/out", "trials=2", *extra], finished, check=False)
        assert res.returncode == 2 and "error: paths.output_dir=" in res.stderr and "Traceback" not in res.stderr


def test_corrupt_checkpoint(finished):
    args = ["trials=4", "seed=5", *FAST]
    run(args, finished)
    folder = [f for f in run_dirs(finished, "runs") if "seed=5" in f.name][0]
    (folder / "result.json").unlink()  # make it an interrupted run with a damaged checkpoint
    (folder / "checkpoint.npz").write_bytes(b"\x80\x04garbage")
    res = run(args, finished, check=False)
    assert res.returncode == 2
    assert f"error: checkpoint {folder / 'checkpoint.npz'} is corrupt" in res.stderr and "Traceback" not in res.stderr


def _run_in_terminal(args, cwd) -> str:
    """run.py on a pseudo-terminal of 120 columns; everything it printed."""
    import fcntl
    import pty
    import struct
    import termios
    pid, fd = pty.fork()
    if pid == 0:  # the child: a terminal of its own, then run.py
        fcntl.ioctl(1, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        os.chdir(cwd)
        os.execv(sys.executable, RUN + list(args))
    data = b""
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    os.waitpid(pid, 0)
    return data.decode(errors="replace")


def test_progress_bar_on_a_terminal_log_lines_otherwise(tmp_path):
    shown = _run_in_terminal(["trials=12", "task.steps=30"], tmp_path)
    assert "12/12 [" in shown and "trial/s" in shown and "reward=" in shown
    res = run(["trials=12", "task.steps=30", "log_every=4", "seed=1"], tmp_path)
    lines = [ln for ln in res.stderr.splitlines() + res.stdout.splitlines() if "recent reward" in ln]
    assert [ln.split(" - ")[1].split("  ")[0] for ln in lines] == ["trial 4/12", "trial 8/12", "trial 12/12"]
    assert all("ETA" in ln for ln in lines)


def test_sweeps_started_in_the_same_second_never_collide(tmp_path):
    commands = [["-m", "seed=0,1", "trials=3", *FAST], ["-m", "seed=0,1", "trials=3", "cpg=S", *FAST]]
    procs = [subprocess.Popen(RUN + c, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for c in commands]
    for p in procs:
        assert p.wait(timeout=600) == 0, p.stderr.read()[-2000:]
    folders = run_dirs(tmp_path)
    assert len(folders) == 4 and len({f.name for f in folders}) == 4
    assert {json.loads((f / "result.json").read_text())["cpg"] for f in folders} == {"H", "S"}


def test_a_finished_run_keeps_the_config_it_was_made_with(tmp_path):
    """A default changed after a run finished: the same command skips it, says so, and leaves its
    .hydra/config.yaml as it was run (Hydra rewrites .hydra/ at every launch; we put it back). The
    changed default is simulated by an override kept out of the folder's name."""
    run(["trials=3", *FAST], tmp_path)
    folder = run_dirs(tmp_path, "runs")[0]
    made_with = (folder / ".hydra" / "config.yaml").read_text()
    assert "solver_iterations: 50" in made_with
    unnamed = "hydra.job.config.override_dirname.exclude_keys=[physics.pybullet.solver_iterations]"
    res = run(["trials=3", *FAST, "physics.pybullet.solver_iterations=20", unnamed], tmp_path)
    assert run_dirs(tmp_path, "runs") == [folder]
    assert "finished under another config" in res.stderr + res.stdout
    assert (folder / ".hydra" / "config.yaml").read_text() == made_with
    res = run(["trials=3", *FAST, "progress=none"], tmp_path)  # a presentation key: no warning
    assert "finished under another config" not in res.stderr + res.stdout and "skipped" in res.stderr + res.stdout


def test_a_key_added_later_with_a_null_default_leaves_a_run_the_same_run(tmp_path):
    """Runs made before a schema gained an optional (null) key, or by a version that wrote null keys
    into its identity, are still the same run: skipped without a warning."""
    from cpg_lab.app.experiment import same_identity
    now = "a: 1\nb:\n  c: 2\n"
    assert same_identity("a: 1\nb:\n  c: 2\n  new: null\n", now) and same_identity(now, now)
    assert not same_identity("a: 1\nb:\n  c: 3\n", now) and not same_identity("a: 1\nb:\n  c: 2\n  new: 0\n", now)
    run(["trials=3", *FAST], tmp_path)
    folder = run_dirs(tmp_path, "runs")[0]
    saved = folder / "run_config" / "identity.yaml"
    assert "null" not in saved.read_text() and "\nphysics:\n" in saved.read_text()
    saved.write_text(saved.read_text().replace("physics:\n", "physics:\n  added_later: null\n", 1))
    res = run(["trials=3", *FAST], tmp_path)
    assert "is finished (result.json): skipped" in res.stderr + res.stdout
    assert "another config" not in res.stderr + res.stdout
