"""The `logger` group (docs/app.md, "Watching runs as they learn"): what TensorBoard and MLflow hold,
read back with their own readers (tensorboard's EventAccumulator, MLflow's client), equals
trials.parquet step for step — also across a crash, a SIGTERM and a SIGKILL with their resumes —,
loggers change no number and no folder, and bad input is one line before the run folder is touched."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import typing
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import CONF, ROOT, compose_config
from cpg_lab import records
from cpg_lab.app import experiment as experiment_module
from cpg_lab.app.experiment import PRESENTATION_KEYS, identity, run_experiment
from cpg_lab.app.loggers import check_logger_choice, check_loggers, options
from cpg_lab.app.loggers.base import EXTRA, metrics_of, wanted
from cpg_lab.app.loggers.mlflow import RUN_FILE
from cpg_lab.app.loggers.tensorboard import event_files
from cpg_lab.app.outputs import TRIALS, RunFolder
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import LoggerConfig

pytest.importorskip("tensorboard")
pytest.importorskip("mlflow")
os.environ.setdefault("MLFLOW_ALLOW_FILE_STORE", "true")  # the tests' own client reads folder stores

RUN = [sys.executable, str(ROOT / "run.py")]
SHORT = ["trials=24", "task.steps=40", "checkpoint_every=5", "eval_every=4", "cpg=C"]
BOTH = ["logger=[tensorboard,mlflow]", "logger.mlflow.every=3"]
EVERY = {"tensorboard": 1, "mlflow": 3}


# -------------------------------------------------------------------- reading back
def tensorboard_curves(folder: Path) -> dict[str, list[tuple[int, float]]]:
    from tensorboard.backend.event_processing.event_accumulator import SCALARS, EventAccumulator

    acc = EventAccumulator(str(folder), size_guidance={SCALARS: 0})  # 0: keep every point
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()[SCALARS]}


def mlflow_run(folder: Path):
    """(the client, the run) that the run folder names in mlflow_run.json."""
    from mlflow.tracking import MlflowClient

    saved = json.loads((folder / RUN_FILE).read_text())
    client = MlflowClient(tracking_uri=saved["tracking_uri"])
    return client, client.get_run(saved["run_id"])


def mlflow_curves(folder: Path) -> dict[str, list[tuple[int, float]]]:
    client, run = mlflow_run(folder)
    return {key: sorted((m.step, m.value) for m in client.get_metric_history(run.info.run_id, key))
            for key in run.data.metrics}


def expected_curves(folder: Path, every: int) -> dict[str, list[tuple[int, float]]]:
    """trials.parquet's numeric columns, at the trials a logger of this `every` sends."""
    frame = pd.read_parquet(folder / TRIALS)
    curves: dict[str, list] = {}
    for row in frame.to_dict("records"):
        step = int(row[records.TRIAL])
        if wanted(every, len(frame), step, row):
            for key, value in metrics_of(row).items():
                curves.setdefault(key, []).append((step, value))
    return curves


def assert_logged_as_parquet(folder: Path, every=EVERY):
    """Both loggers hold trials.parquet's values, each step once (TensorBoard's scalars are float32)."""
    frame = pd.read_parquet(folder / TRIALS)
    numeric = {c for c in frame.columns if c != records.TRIAL and pd.api.types.is_numeric_dtype(frame[c])}
    tb = tensorboard_curves(folder)
    want = expected_curves(folder, every["tensorboard"])
    assert set(tb) == set(want) == numeric
    for key, points in want.items():
        assert [s for s, _ in tb[key]] == [s for s, _ in points], f"tensorboard {key}: steps"
        assert [v for _, v in tb[key]] == [float(np.float32(v)) for _, v in points], f"tensorboard {key}: values"
    ml = mlflow_curves(folder)
    want = expected_curves(folder, every["mlflow"])
    assert set(want) == numeric and set(want) <= set(ml)
    for key, points in want.items():
        assert ml[key] == points, f"mlflow {key}: its (step, value) pairs are not trials.parquet's"
    result = json.loads((folder / "result.json").read_text())
    finals = {k: v for k, v in result.items() if k.startswith("final_") and isinstance(v, (int, float))}
    assert set(ml) - set(want) == set(finals) | {"wall_time_s"}
    for key, value in finals.items():
        assert ml[key] == [(result["trials"] - 1, float(value))]


# -------------------------------------------------------------------- in-process runs
def config(tmp_path: Path, *overrides):
    return compose_config([*SHORT, *BOTH, f"paths.output_dir={tmp_path / 'outputs'}", *overrides])


class Crash(Exception):
    pass


def crash_at(monkeypatch, trial_no: int):
    """Experiment.trial raises at trial `trial_no`: a run cut short between two checkpoints."""
    real = experiment_module.Experiment.trial

    def trial(self, t):
        if t == trial_no:
            raise Crash(f"cut at {t}")
        return real(self, t)
    monkeypatch.setattr(experiment_module.Experiment, "trial", trial)


def test_both_loggers_hold_trials_parquet_step_for_step_and_change_no_number(tmp_path):
    folder = tmp_path / "outputs" / "runs" / "default" / "with"
    run_experiment(config(tmp_path), folder)
    assert_logged_as_parquet(folder)
    _, run = mlflow_run(folder)
    assert run.info.status == "FINISHED" and run.data.tags["hand"] == "icub"
    assert (tmp_path / "mlruns").is_dir()                               # beside outputs/, by default
    plain = tmp_path / "plain"
    run_experiment(compose_config([*SHORT, f"paths.output_dir={tmp_path / 'outputs'}"]), plain)
    assert not event_files(plain) and not (plain / RUN_FILE).exists()
    for name in [TRIALS, "run_config/identity.yaml", *(f"rollouts/{p.name}" for p in (plain / "rollouts").iterdir())]:
        assert (folder / name).read_bytes() == (plain / name).read_bytes(), name


def test_a_run_cut_short_between_checkpoints_resumes_its_curves_without_a_duplicate(tmp_path, monkeypatch):
    """Cut at trial 13 (checkpoint at 10): both loggers had 10–12 already; the resumed run computes
    them again, and each curve still has every step once, with trials.parquet's values."""
    folder = tmp_path / "run"
    crash_at(monkeypatch, 13)
    with pytest.raises(Crash):
        run_experiment(config(tmp_path), folder)
    assert max(s for s, _ in tensorboard_curves(folder)["reward"]) == 12
    assert max(s for s, _ in mlflow_curves(folder)["reward"]) == 11    # every 3rd: 2, 5, 8, 11
    assert mlflow_run(folder)[1].info.status == "FAILED"
    run_id = mlflow_run(folder)[1].info.run_id
    monkeypatch.undo()
    run_experiment(config(tmp_path), folder)
    assert len(event_files(folder)) == 2 and mlflow_run(folder)[1].info.run_id == run_id
    assert_logged_as_parquet(folder)


def test_a_logger_turned_on_for_a_resumed_run_gets_its_curves_from_trial_0(tmp_path, monkeypatch):
    folder = tmp_path / "run"
    crash_at(monkeypatch, 13)
    with pytest.raises(Crash):
        run_experiment(compose_config([*SHORT, f"paths.output_dir={tmp_path / 'outputs'}"]), folder)
    monkeypatch.undo()
    run_experiment(config(tmp_path), folder)
    assert_logged_as_parquet(folder)


def test_overwrite_starts_new_curves(tmp_path):
    folder = tmp_path / "run"
    run_experiment(config(tmp_path), folder)
    old_id = mlflow_run(folder)[1].info.run_id
    client = mlflow_run(folder)[0]
    run_experiment(config(tmp_path, "overwrite=true", "seed=1"), folder)
    assert mlflow_run(folder)[1].info.run_id != old_id
    assert client.get_run(old_id).info.lifecycle_stage == "deleted"     # one MLflow run per job
    assert len(event_files(folder)) == 1
    assert_logged_as_parquet(folder)


class Failing:
    name, every = "failing", 1

    def log(self, step, values):
        raise OSError("the server went away")

    def close(self, status):
        self.closed = status


def test_a_logger_that_fails_mid_run_is_dropped_and_the_run_goes_on(caplog):
    from cpg_lab.app.loggers import Loggers

    failing = Failing()
    loggers = Loggers([failing], trials=3)
    loggers.log(0, {records.TRIAL: 0, records.REWARD: 1.0})
    loggers.log(1, {records.TRIAL: 1, records.REWARD: 1.0})              # no longer asked
    assert not loggers and failing.closed == "failed"
    assert [r.getMessage() for r in caplog.records] == [
        "logger=failing failed (OSError: the server went away): the run goes on without it"]


# -------------------------------------------------------------------- presentation, not identity
def test_the_logger_names_no_folder_and_decides_no_number():
    assert "logger" in PRESENTATION_KEYS
    assert identity(compose_config(BOTH)) == identity(compose_config([]))
    hydra = yaml.safe_load((CONF / "hydra" / "default.yaml").read_text())
    excluded = set(hydra["job"]["config"]["override_dirname"]["exclude_keys"])
    leaves = {f"logger.{name}.{key}" for name, hint in typing.get_type_hints(LoggerConfig).items()
              for key in typing.get_type_hints(typing.get_args(hint)[0])}
    assert {"logger"} | leaves <= excluded, "a logger key would name run folders"


def test_every_logger_option_composes_and_several_at_once():
    assert options() == ["none", "mlflow", "tensorboard"]
    assert compose_config([]).logger == {"tensorboard": None, "mlflow": None}
    cfg = compose_config(["logger=[tensorboard,mlflow]", "log_every=7", "experiment_name=e"])
    assert cfg.logger.tensorboard.every == 1 and cfg.logger.mlflow.every == 7 and cfg.logger.mlflow.experiment == "e"


@pytest.mark.parametrize("argv", [["logger=wandb"], ["logger=[tensorboard,wandb]"], ["-m", "logger=none,wandb"]])
def test_an_unknown_logger_is_one_line_naming_the_valid_ones(argv):
    with pytest.raises(ConfigError, match=r"logger=wandb: no such logger; the loggers are none, mlflow, tensorboard"):
        check_logger_choice(argv)
    check_logger_choice(["logger=[tensorboard,mlflow]", "seed=1"])


def test_the_tracking_uri_is_a_folder_beside_outputs_by_default_else_as_given(tmp_path):
    from cpg_lab.app.loggers.mlflow import tracking_uri

    def uri(*overrides):
        return tracking_uri(compose_config(["logger=mlflow", f"paths.output_dir={tmp_path / 'out'}", *overrides]))
    assert uri() == (tmp_path / "mlruns").as_uri()
    assert uri(f"logger.mlflow.tracking_uri={tmp_path / 'store'}") == (tmp_path / "store").as_uri()
    assert uri("logger.mlflow.tracking_uri=http://127.0.0.1:5000") == "http://127.0.0.1:5000"
    assert uri("logger.mlflow.tracking_uri=databricks") == "databricks"


@pytest.mark.parametrize("module, choice", [("tensorboard", "tensorboard"), ("mlflow", "mlflow")])
def test_a_missing_extra_is_one_line_naming_it(monkeypatch, module, choice):
    monkeypatch.setitem(sys.modules, module, None)   # as if not installed: import and find_spec fail
    with pytest.raises(ConfigError) as err:
        check_loggers(compose_config([f"logger={choice}"]))
    assert str(err.value) == f"logger={choice} needs the {module} package, which is not installed: {EXTRA}"


# -------------------------------------------------------------------- run.py, in subprocesses
def run(args, cwd, check=True, timeout=600):
    res = subprocess.run(RUN + list(args), cwd=cwd, capture_output=True, text=True, timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"run.py {' '.join(args)} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return res


def folder_of(cwd: Path) -> Path:
    (folder,) = [p for p in (cwd / "outputs" / "runs").glob("*/*") if (p / ".hydra").is_dir()]
    return folder


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: "), res.stderr[-2000:]
    return lines[0]


def snapshot(folder: Path) -> dict:
    return {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_bad_logger_input_through_run_py_is_one_line_and_touches_nothing(tmp_path):
    """An unknown logger, an unreachable tracking server and the missing extra: exit 2, one line,
    before Hydra writes anything; an existing (interrupted) run folder stays byte for byte."""
    res = run(["logger=wandb"], tmp_path, check=False)
    assert "none, mlflow, tensorboard" in one_error_line(res) and not (tmp_path / "outputs").exists()
    run(["trials=6", "task.steps=30", "checkpoint_every=3"], tmp_path)
    folder = folder_of(tmp_path)
    (folder / "result.json").unlink()
    before = snapshot(folder)
    t0 = time.perf_counter()
    res = run(["trials=6", "task.steps=30", "checkpoint_every=3", "logger=mlflow",
               "logger.mlflow.tracking_uri=http://127.0.0.1:9"], tmp_path, check=False)
    assert time.perf_counter() - t0 < 30
    line = one_error_line(res)
    assert "logger.mlflow.tracking_uri=http://127.0.0.1:9 cannot be reached" in line
    assert snapshot(folder) == before and not (tmp_path / "mlruns").exists()
    argv = ["run.py", "trials=6", "task.steps=30", "checkpoint_every=3", "logger=tensorboard"]
    hide = f"import runpy, sys; sys.modules['tensorboard'] = None; sys.argv = {argv!r}; " \
           f"runpy.run_path({str(ROOT / 'run.py')!r}, run_name='__main__')"
    res = subprocess.run([sys.executable, "-c", hide], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert EXTRA in one_error_line(res) and snapshot(folder) == before


LONG = ["trials=60", "task.steps=40", "checkpoint_every=7", "cpg=C", "logger=[tensorboard,mlflow]",
        "logger.mlflow.every=1", "logger.tensorboard.flush_secs=0.05"]


def wait_for_step(cwd: Path, past: int, timeout=300) -> None:
    """Until MLflow's file store has a reward logged past trial `past`, not at a checkpoint's trial."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        for path in (cwd / "mlruns").glob("*/*/metrics/reward"):
            lines = path.read_text().splitlines()
            step = int(lines[-1].split()[2]) if lines and len(lines[-1].split()) == 3 else -1
            if step > past and (step + 1) % 7 in (1, 2, 3):  # trials past a checkpoint, the next not near
                return
        time.sleep(0.01)
    raise AssertionError(f"no step past {past} after {timeout} s")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_signal_and_a_resume_leave_each_curve_whole_and_a_skip_logs_nothing(tmp_path, sig):
    """SIGTERM stops after a trial with a checkpoint; SIGKILL lands between checkpoints, after both
    loggers had trials that the resumed run computes again. Either way, once resumed both curves
    equal trials.parquet step for step, in the same MLflow run; after SIGTERM's, the finished run,
    skipped by the same command, logs nothing more."""
    proc = subprocess.Popen(RUN + LONG, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_for_step(tmp_path, 15)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == (128 + sig if sig == signal.SIGTERM else -sig), stderr[-2000:]
    folder = folder_of(tmp_path)
    assert not (folder / "result.json").exists()
    state_trial = int(RunFolder(folder).load_checkpoint()[0]["next_trial"])
    logged = max(s for s, _ in mlflow_curves(folder)["reward"])
    if sig == signal.SIGKILL:   # what the resume must not log twice is there
        assert logged >= state_trial, (logged, state_trial)
        assert max(s for s, _ in tensorboard_curves(folder)["reward"]) >= state_trial
    else:
        assert logged == state_trial - 1 and mlflow_run(folder)[1].info.status == "KILLED"
    run_id = mlflow_run(folder)[1].info.run_id
    res = run(LONG, tmp_path)
    assert f"resuming {folder} at trial {state_trial} of 60" in res.stdout + res.stderr
    assert mlflow_run(folder)[1].info.run_id == run_id
    assert_logged_as_parquet(folder, {"tensorboard": 1, "mlflow": 1})
    client, mrun = mlflow_run(folder)
    assert mrun.data.params == {"trials": "60", "task.steps": "40", "checkpoint_every": "7", "cpg": "C"}
    assert mrun.data.tags["override.logger"] == "[tensorboard,mlflow]" and mrun.info.run_name == folder.name
    if sig == signal.SIGKILL:
        return
    logged_files = lambda: ({p.name: p.read_bytes() for p in event_files(folder)},
                            {p: p.read_bytes() for p in sorted((tmp_path / "mlruns").rglob("*")) if p.is_file()})
    before = logged_files()
    res = run(LONG, tmp_path)
    assert "is finished (result.json): skipped" in res.stdout + res.stderr
    assert logged_files() == before
