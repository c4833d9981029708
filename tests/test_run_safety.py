"""Runs that survive a shared folder and a cluster (docs/app.md): checkpoints that are data, one owner
per run folder, clean stops, writes that fail without losing anything. Real run.py in subprocesses,
real physics; the only thing simulated is a full disk (an OSError from the operating system)."""
from __future__ import annotations

import errno
import json
import os
import pickle
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, compose_config
from cpg_lab.app.lock import LOCK
from cpg_lab.app.outputs import (CHECKPOINT, LEGACY_CHECKPOINT, TRIALS, RunFolder, checkpoint_bytes,
                                 read_checkpoint_bytes, to_plain)
from cpg_lab.learners import build_learner, input_code

pytestmark = pytest.mark.slow  # real runs of run.py, signals, launchers: `pytest -m "not slow"` skips them

RUN = [sys.executable, str(ROOT / "run.py")]
LONG = ["trials=80", "task.steps=40", "checkpoint_every=5", "cpg=C"]   # a few seconds: time to interrupt it
SHORT = ["trials=6", "task.steps=30", "checkpoint_every=3"]
X = input_code(0.03, "sphere", 0.05)


def run(args, cwd, check=True):
    res = subprocess.run(RUN + list(args), cwd=cwd, capture_output=True, text=True, timeout=600)
    if check and res.returncode != 0:
        raise AssertionError(f"run.py {' '.join(args)} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return res


def start(args, cwd):
    return subprocess.Popen(RUN + list(args), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(cwd: Path, name: str, timeout=300) -> Path:
    deadline = time.time() + timeout
    while time.time() < deadline:
        found = list(cwd.rglob(name))
        if found:
            return found[0]
        time.sleep(0.02)
    raise AssertionError(f"no {name} under {cwd} after {timeout} s")


def folder_of(cwd: Path, kind="runs") -> Path:
    (folder,) = [p for p in (cwd / "outputs" / kind).glob("*/*") if (p / ".hydra").is_dir()]
    return folder


def trials(folder: Path) -> pd.DataFrame:
    return pd.read_parquet(folder / TRIALS)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The LONG run, start to end without a stop: what every stopped and resumed run must equal."""
    cwd = tmp_path_factory.mktemp("uninterrupted")
    run(LONG, cwd)
    return trials(folder_of(cwd))


@pytest.fixture(scope="module")
def short_template(tmp_path_factory):
    """A finished SHORT run, made once; `interrupted` copies it and removes its result.json."""
    cwd = tmp_path_factory.mktemp("short")
    run(SHORT, cwd)
    return cwd


@pytest.fixture
def interrupted(short_template, tmp_path):
    """(cwd, run folder) of a SHORT run whose result.json is gone: what the next command resumes."""
    cwd = tmp_path / "cwd"
    shutil.copytree(short_template, cwd)
    folder = folder_of(cwd)
    (folder / "result.json").unlink()
    return cwd, folder


def one_error_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.startswith(("error:", "skipped:"))]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr[-2000:]
    return lines[0]


# -------------------------------------------------------------------- checkpoints are data
def reward_of(y) -> float:
    return float(np.sin(5 * y).sum())   # a reward that depends on the proposal


def play_from(learner, t0, n):
    """Trials t0..n-1, with a noise-free look (greedy) every 7th: what a run does between checkpoints."""
    out = []
    for t in range(t0, n):
        y = learner.ask(X)
        out.append(y)
        learner.tell(reward_of(y))
        if t % 7 == 0:
            out.append(learner.greedy(X))
    return out


@pytest.mark.parametrize("name", ["actor_critic", "cma_es", "random_search"])
@pytest.mark.parametrize("stop_at, mid_trial", [(0, True), (55, False), (57, True), (198, False)])
def test_a_learner_state_is_plain_data_and_resumes_bit_for_bit(name, stop_at, mid_trial):
    """state_dict() → checkpoint bytes (JSON + arrays, no pickle) → a learner built with another seed:
    its proposals and greedy outputs equal those of never stopping (CMA-ES: 55 and 57 are inside a
    population of 11, 198 ends one; mid_trial: between ask and tell)."""
    cfg = compose_config([f"learner={name}"]).learner
    expected = play_from(build_learner(cfg, 12, len(X), 400, 3), 0, 300)
    first = build_learner(cfg, 12, len(X), 400, 3)
    got = play_from(first, 0, stop_at)
    pending = first.ask(X) if mid_trial else None
    to_plain(first.state_dict())                                       # plain data all through
    blob = checkpoint_bytes({"learner": first.state_dict()}, pd.DataFrame({"trial": [0]}).to_parquet())
    state, _ = read_checkpoint_bytes(blob)
    resumed = build_learner(cfg, 12, len(X), 400, 999)
    resumed.load_state_dict(state["learner"])
    assert resumed.trial == first.trial and resumed.noise_amplitude == first.noise_amplitude
    t = stop_at
    if mid_trial:
        got.append(pending)
        resumed.tell(reward_of(pending))
        if t % 7 == 0:
            got.append(resumed.greedy(X))
        t += 1
    got.extend(play_from(resumed, t, 300))
    assert len(got) == len(expected)
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))


def test_an_old_pickle_is_refused_unread(interrupted):
    """A pickle that would create a file when loaded: the run refuses it in one line, exit 2, and the
    file is never created."""
    tmp_path, folder = interrupted
    (folder / CHECKPOINT).unlink()
    control = tmp_path / "a_pickle_ran"
    pickle.loads(pickle.dumps(_Payload(control)))
    assert control.exists()                                             # the payload is live
    marker = tmp_path / "the_pickle_ran"
    (folder / LEGACY_CHECKPOINT).write_bytes(pickle.dumps(_Payload(marker)))
    res = run(SHORT, tmp_path, check=False)
    line = one_error_line(res.stderr)
    assert res.returncode == 2 and not marker.exists()
    assert str(folder / LEGACY_CHECKPOINT) in line and "delete it" in line


class _Payload:
    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


@pytest.mark.parametrize("damage", ["truncated", "newer_version", "not_a_checkpoint"])
def test_a_corrupt_checkpoint_of_the_new_format_is_one_line(interrupted, damage):
    tmp_path, folder = interrupted
    path = folder / CHECKPOINT
    data = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(data[: len(data) // 2])
    else:
        state, rows = read_checkpoint_bytes(data)
        import io
        archive = dict(np.load(io.BytesIO(data), allow_pickle=False))
        meta = json.loads(archive["meta"].tobytes())
        meta.update({"version": 99} if damage == "newer_version" else {"format": "something else"})
        archive["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
        buf = io.BytesIO()
        np.savez(buf, **archive)
        path.write_bytes(buf.getvalue())
    res = run(SHORT, tmp_path, check=False)
    line = one_error_line(res.stderr)
    assert res.returncode == 2 and str(path) in line
    assert ("newer than this cpg_lab reads" if damage == "newer_version" else "is corrupt") in line
    assert not (folder / "result.json").exists()


def proposals(learner, n):
    out = []
    for _ in range(n):
        out.append(learner.ask(X))
        learner.tell(reward_of(out[-1]))
    return out


def test_a_preempted_submitit_job_is_requeued_and_resumes(tmp_path):
    """submitit's preemption signal (SIGUSR2, sent to the job as its local launcher does in a timeout):
    the job finishes its trial, writes its checkpoint, submitit requeues it, and the requeued job
    resumes to the numbers of the basic launcher."""
    args = ["-m", "seed=0", *LONG]
    for name in ("basic", "submitit"):
        (tmp_path / name).mkdir()
    run(args, tmp_path / "basic")
    basic, tmp_path = tmp_path / "basic", tmp_path / "submitit"
    proc = start([*args, "hydra/launcher=submitit_local"], tmp_path)
    lock = wait_for(tmp_path / "outputs", LOCK)
    wait_for(tmp_path / "outputs", CHECKPOINT)
    job_pid = json.loads(lock.read_text())["pid"]
    os.kill(job_pid, signal.SIGUSR2)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr[-3000:]
    folder = folder_of(tmp_path, "multirun")
    log = (folder / "run.log").read_text()
    assert "stopped by SIGUSR2 after trial" in log and f"resuming {folder} at trial" in log, log[-3000:]
    assert json.loads((folder / "result.json").read_text())["pid"] != job_pid  # finished by the requeued job
    pd.testing.assert_frame_equal(trials(folder), trials(folder_of(basic, "multirun")), check_exact=True)


# -------------------------------------------------------------------- one owner per run
def test_a_second_process_on_a_run_folder_exits_2_naming_the_holder(tmp_path, uninterrupted):
    first = start(LONG, tmp_path)
    lock = wait_for(tmp_path, LOCK)
    wait_for(tmp_path, CHECKPOINT)
    holder = json.loads(lock.read_text())
    assert holder["pid"] == first.pid and holder["host"] == socket.gethostname()
    first.send_signal(signal.SIGSTOP)   # it holds the folder, mid-run, however slow the second one starts
    try:
        second = run(LONG, tmp_path, check=False)
    finally:
        first.send_signal(signal.SIGCONT)
    line = one_error_line(second.stderr)
    assert second.returncode == 2 and f"is in use by pid {first.pid} on {socket.gethostname()}" in line
    _, stderr = first.communicate(timeout=300)
    assert first.returncode == 0, stderr[-2000:]
    folder = folder_of(tmp_path)
    pd.testing.assert_frame_equal(trials(folder), uninterrupted, check_exact=True)
    assert not (folder / LOCK).exists()


def test_in_a_sweep_the_held_job_is_skipped_and_the_others_go_on(tmp_path):
    first = start(["-m", "seed=0", *LONG], tmp_path)
    wait_for(tmp_path, LOCK)
    first.send_signal(signal.SIGSTOP)   # it holds its job's folder however slow the sweep starts
    try:
        sweep = run(["-m", "seed=0,1", *LONG], tmp_path)
    finally:
        first.send_signal(signal.SIGCONT)
    line = one_error_line(sweep.stderr)
    assert line.startswith("skipped: run folder ") and f"in use by pid {first.pid}" in line
    assert first.wait(timeout=300) == 0
    results = {json.loads(p.read_text())["seed"]: json.loads(p.read_text())["pid"]
               for p in (tmp_path / "outputs" / "multirun").rglob("result.json")}
    assert results[0] == first.pid and results[1] != first.pid


def test_a_stale_lock_is_taken_over(interrupted):
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    tmp_path, folder = interrupted
    stale = {"host": socket.gethostname(), "pid": gone.pid, "started_at": "2026-01-01T00:00:00Z"}
    (folder / LOCK).write_text(json.dumps(stale) + "\n")
    res = run(SHORT, tmp_path)
    assert f"took over the stale lock {folder / LOCK} of pid {gone.pid} on {socket.gethostname()}" in res.stdout
    assert (folder / "result.json").is_file() and not (folder / LOCK).exists()


@pytest.mark.parametrize("kind", ["foreign_text", "folder"])
def test_a_lock_file_that_is_not_ours_is_one_line(interrupted, kind):
    tmp_path, folder = interrupted
    if kind == "folder":
        (folder / LOCK).mkdir()
    else:
        (folder / LOCK).write_text("held by the nightly backup\n")
    res = run(SHORT, tmp_path, check=False)
    line = one_error_line(res.stderr)
    assert res.returncode == 2 and str(folder / LOCK) in line and "not a cpg_lab run lock" in line
    assert not (folder / "result.json").exists() and (folder / LOCK).exists()


def test_a_run_folder_on_a_read_only_disk_is_one_line(interrupted):
    tmp_path, folder = interrupted
    mounted = os.geteuid() == 0
    if mounted:   # root writes through permissions: make the folder a read-only mount
        if subprocess.run(["mount", "--bind", folder, folder]).returncode != 0:
            pytest.skip("cannot bind-mount here")
        subprocess.run(["mount", "-o", "remount,ro,bind", folder, folder], check=True)
    else:
        folder.chmod(0o555)
    try:
        res = run(SHORT, tmp_path, check=False)
    finally:
        if mounted:
            subprocess.run(["umount", folder], check=True)
        else:
            folder.chmod(0o755)
    line = one_error_line(res.stderr)
    assert res.returncode == 2 and f"run folder {folder} cannot be written" in line
    assert not (folder / "result.json").exists()


# -------------------------------------------------------------------- failed writes
@pytest.mark.parametrize("target", [CHECKPOINT, TRIALS])
def test_a_write_failing_for_a_full_disk_keeps_the_previous_files_whole(tmp_path, monkeypatch, target):
    """ENOSPC from the operating system on the second write of `target` (trial 10 of 12): one line naming
    the path; the files of the checkpoint at trial 5 are as they were, no temporary file is left, the
    lock is released, and the run resumes to the trials of one that never failed."""
    from cpg_lab.app.experiment import run_experiment
    from cpg_lab.app.outputs import WriteFailed
    overrides = ["trials=12", "task.steps=30", "checkpoint_every=5"]
    run_experiment(compose_config(overrides), tmp_path / "whole")
    folder = tmp_path / "full"
    real_fsync, seen, before = os.fsync, [], {}

    def fsync(fd):
        name = os.readlink(f"/proc/self/fd/{fd}")
        if Path(name).name.startswith(f".{target}."):
            seen.append(name)
            if len(seen) == 2:
                before.update({n: (folder / n).read_bytes() for n in (CHECKPOINT, TRIALS)})
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_fsync(fd)
    monkeypatch.setattr(os, "fsync", fsync)
    with pytest.raises(WriteFailed) as err:
        run_experiment(compose_config(overrides), folder)
    monkeypatch.setattr(os, "fsync", real_fsync)
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"could not write {folder / target} (No space left on device)")
    assert {n: (folder / n).read_bytes() for n in (CHECKPOINT, TRIALS)} == before
    assert RunFolder(folder).load_checkpoint()[0]["next_trial"] == 5
    assert not list(folder.glob(".*.tmp")) and not (folder / LOCK).exists() and not (folder / "result.json").exists()
    run_experiment(compose_config(overrides), folder)
    pd.testing.assert_frame_equal(trials(folder), trials(tmp_path / "whole"), check_exact=True)
