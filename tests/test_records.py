"""The output contract (cpg_lab/records.py): a run made by the real app, read back through it, and
one of its rollouts replayed from its recorded parameters to the same q_des, bit for bit."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from cpg_lab import records
from cpg_lab.app.code_version import code_version
from cpg_lab.cpg.network import CPGNetwork
from cpg_lab.rollout import act
from cpg_lab.sim.engines import make_simulation

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("records")
    args = ["cpg=C", "trials=4", "task.steps=40", "rollout_trials=[0,-1]", "final_fraction=0.5"]
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), *args], cwd=cwd, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    (folder,) = [p.parent for p in (cwd / "outputs" / "runs").rglob("result.json")]
    return folder


def test_a_run_reads_back_through_the_contract(run_folder):
    run = records.read_run(run_folder)
    assert run.finished and run.result["schema_version"] == records.SCHEMA_VERSION
    assert set(run.result) == set(records.RESULT_KEYS)
    assert run.result["code"] == code_version()            # the checkout the run was made from
    assert run.config.learner.eta_actor == 0.1 and run.config.cpg.name == "C"  # defaults filled
    assert list(run.trials[records.TRIAL]) == [0, 1, 2, 3]
    # the run's own final fraction: the last 2 of 4 trials, in result.json and in the reader alike
    assert run.result["final_trials"] == records.final_trials(4, 0.5) == 2
    assert run.final_reward() == run.result["final_reward"] == float(np.mean(run.trials["reward"].iloc[-2:]))
    assert list(run.evaluations[records.TRIAL]) == [0, 3]
    assert run.evaluations[records.REWARD_EVAL].iloc[-1] == run.result["final_reward_eval"]
    assert [r.trial for r in run.rollouts] == [0, 3] and all(r.parameters for r in run.rollouts)


def test_a_rollout_replays_from_its_recorded_parameters_bit_for_bit(run_folder):
    run = records.read_run(run_folder)
    rollout = run.rollouts[-1]
    frame = rollout.frame()
    net = CPGNetwork.from_config(run.config.cpg, records.DOF_SLOTS)
    assert rollout.parameters["parameters"] == net.decode(rollout.y)
    sim = make_simulation(run.config)
    try:
        steps, dt = int(run.config.task.steps), records.control_step(run.config)
        out, record = act(net, sim, rollout.y, steps, dt)
    finally:
        sim.close()
    np.testing.assert_array_equal(record.q_des, frame[records.dof_columns("q_des")].to_numpy())
    np.testing.assert_array_equal(out, frame[records.dof_columns("out")].to_numpy())
    assert np.array_equal(frame[records.TIME].to_numpy(), np.arange(1, steps + 1) * dt)


def test_the_rollout_parameters_are_plain_json(run_folder):
    params = json.loads((run_folder / "rollouts" / "trial_000000.json").read_text())
    assert params["trial"] == 0 and len(params["y"]) == 12 and set(params["parameters"]) >= {"C.nu", "C.R1"}


@pytest.mark.parametrize("trials, fraction, expected", [(5000, 0.05, 250), (50, 0.05, 3), (6, 0.05, 1),
                                                        (100, 0.07, 7), (3, 1.0, 3)])
def test_final_trials_rounds_the_fraction_up(trials, fraction, expected):
    assert records.final_trials(trials, fraction) == expected


def test_downsampled_rows_weigh_by_their_trials():
    rewards = np.array([1.0, 2.0, 3.0])
    assert records.final_reward(rewards, 0.5, trials_in_row=[2, 2, 2]) == pytest.approx(8 / 3)  # 3, 3, 2


def test_a_corrupt_result_json_is_named_corrupt_everywhere(run_folder, tmp_path):
    import shutil

    import analysis
    parts = run_folder.parts
    folder = tmp_path.joinpath(*parts[parts.index("outputs"):])   # where the same command writes, from tmp_path
    shutil.copytree(run_folder, folder)
    (folder / records.RESULT).write_text('{"final_reward": 1.')   # cut short
    with pytest.raises(ValueError, match=r"^result\.json corrupt \(JSONDecodeError"):
        records.read_result(folder)
    (folder / records.RESULT).write_text("[1, 2]")
    with pytest.raises(ValueError, match=r"corrupt \(a JSON list, not an object\)"):
        records.read_result(folder)
    (folder / records.RESULT).write_text('{"final_reward": 1.')
    # the analysis skips it as corrupt, in one line naming the folder
    with pytest.raises(analysis.NoRunsError, match=r"\(1 skipped\)"):
        analysis.load_runs(tmp_path, quiet=True)
    shown = subprocess.run([sys.executable, "-m", "analysis", str(tmp_path), "--out", str(tmp_path / "f")], cwd=ROOT,
                           capture_output=True, text=True, timeout=600)
    assert f"skipped run folder {folder}: result.json corrupt (JSONDecodeError" in shown.stdout.replace("[1, 2]", ""), \
        shown.stdout
    # the run does not take it for finished, nor overwrite it: one line, exit 2, the file as it was
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), "cpg=C", "trials=4", "task.steps=40",
                          "rollout_trials=[0,-1]", "final_fraction=0.5"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr[-2000:]
    last = res.stderr.strip().splitlines()[-1]
    assert "result.json corrupt" in last and "delete it" in last, last
    kept = lambda p: ".hydra" not in p.parts and p.name != "run.log"   # noqa: E731 - Hydra's own, rewritten per launch
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file() and kept(p)} == \
        {p: b for p, b in before.items() if kept(p)}


def test_coast_share_is_the_travel_made_in_steps_that_end_untouched():
    # from the start state's angle 0: the steps travel 0.5, 0.5, 1, 0.5, 0, 0.5 rad (3 in all)
    angle = np.array([0.5, 1.0, 2.0, 2.5, 2.5, 2.0])
    contact = np.array([1, 1, 0, 0, 0, 2], dtype=np.int8)   # steps 2-4 end untouched: 1 + 0.5 + 0 of 3
    assert records.coast_share(angle, contact) == 0.5
    assert records.coast_share(angle, np.zeros(6, dtype=np.int8)) == 1.0      # a flick's coast, all of it
    assert records.coast_share(angle, np.full(6, 3, dtype=np.int8)) == 0.0    # turned only while held
    assert records.coast_share(np.zeros(4), np.zeros(4, dtype=np.int8)) == 0.0  # no travel, no coast
