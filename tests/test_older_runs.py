"""Run folders of an earlier schema read, resume and skip on today's (cpg_lab/config/upgrade.py,
cpg_lab/records.py): `task.max_size` is read as `learner.input.max_size`, `controller.name` is dropped,
trials.parquet's `object` column is `trial_object`, a config without `task.reward_unit` counted in rad;
committed reference runs are the older folders."""
from __future__ import annotations

import logging
import shutil

import pandas as pd
import pytest
import yaml
from omegaconf import OmegaConf

from conftest import ROOT, at_trial, compose_config, interrupt
from cpg_lab import records
from cpg_lab.app import experiment
from cpg_lab.app.outputs import CHECKPOINT, FIRST_HYDRA, IDENTITY, RunFolder, read_checkpoint_bytes
from cpg_lab.config.upgrade import upgraded

# made before the moves: task.max_size, controller.name, and a per-trial `object` column
CURRICULUM_RUN = ROOT / "results/across_objects/across_objects/cpg=H,curriculum.held_out=sphere_medium,seed=0"


def earlier(plain: dict) -> dict:
    """Today's config as the earlier schema had it."""
    old = {k: (dict(v) if isinstance(v, dict) else v) for k, v in plain.items()}
    old["learner"] = {k: v for k, v in plain["learner"].items() if k != "input"}
    old["task"] = {**plain["task"], "max_size": plain["learner"]["input"]["max_size"]}
    old["controller"] = {"name": "pd", **plain["controller"]}
    return old


def test_upgraded_moves_and_drops_and_leaves_todays_config_alone():
    today = OmegaConf.to_container(compose_config([]))
    assert upgraded(today) == today
    old = earlier(today)
    assert old != today and upgraded(old) == today
    assert upgraded({"task": {"max_size": 0.05}})["learner"] == {"input": {"max_size": 0.05}}


def test_a_committed_run_of_an_earlier_schema_reads_on_todays():
    saved = yaml.safe_load((CURRICULUM_RUN / ".hydra" / "config.yaml").read_text())
    assert "max_size" in saved["task"] and saved["controller"]["name"] == "pd"          # as it was made
    assert "object" in pd.read_parquet(CURRICULUM_RUN / records.TRIALS).columns
    run = records.read_run(CURRICULUM_RUN)
    assert records.setting(run.settings, "learner.input.max_size") == saved["task"]["max_size"]
    assert "max_size" not in run.settings["task"] and "name" not in run.settings["controller"]
    assert run.config.learner.input.max_size == saved["task"]["max_size"]              # typed on today's
    assert "reward_unit" not in saved["task"] and run.config.task.reward_unit == "rad"  # the one unit then
    assert records.TRIAL_OBJECT in run.trials.columns and "object" not in run.trials.columns
    assert set(run.trials[records.TRIAL_OBJECT]) <= set(saved["curriculum"]["objects"])


def identity_of(overrides=()) -> str:
    return experiment.identity(experiment.prepare_config(compose_config(overrides)))


def test_an_identity_of_an_earlier_schema_is_todays_and_another_config_is_not():
    me = identity_of(["cpg=C"])
    old = OmegaConf.to_yaml(OmegaConf.create(earlier(yaml.safe_load(me))), sort_keys=True)
    assert old != me and experiment.same_identity(old, me) and experiment.same_identity(me, me)
    assert not experiment.same_identity(old.replace("max_size: 0.036", "max_size: 0.05"), me)
    assert not experiment.same_identity(identity_of(["cpg=S"]), me)
    assert not experiment.same_identity("{not: [a config", me)


def as_earlier_schema(folder) -> None:
    """Rewrite a run folder's checkpoint and kept identity as the earlier schema wrote them."""
    run = RunFolder(folder)
    state, rows = read_checkpoint_bytes(run.checkpoint_path.read_bytes())
    state["config"] = OmegaConf.to_yaml(OmegaConf.create(earlier(yaml.safe_load(state["config"]))), sort_keys=True)
    run.save_checkpoint(state, rows.rename(columns={records.TRIAL_OBJECT: "object"}).to_parquet(index=False))
    (folder / FIRST_HYDRA / IDENTITY).write_text(state["config"])


@pytest.mark.slow
def test_a_checkpoint_of_an_earlier_schema_resumes_and_a_finished_run_skips_quietly(tmp_path, monkeypatch, caplog):
    overrides = ["cpg=C", "trials=8", "task.steps=30", "checkpoint_every=3"]
    experiment.run_experiment(compose_config(overrides), tmp_path / "straight")
    at_trial(monkeypatch, 5, interrupt)
    with pytest.raises(KeyboardInterrupt):                     # the checkpoint at 3 stays
        experiment.run_experiment(compose_config(overrides), tmp_path / "resumed")
    monkeypatch.undo()
    as_earlier_schema(tmp_path / "resumed")
    experiment.run_experiment(compose_config(overrides), tmp_path / "resumed")
    resumed = pd.read_parquet(tmp_path / "resumed" / records.TRIALS)
    pd.testing.assert_frame_equal(resumed, pd.read_parquet(tmp_path / "straight" / records.TRIALS), check_exact=True)
    assert list(resumed.columns[:2]) == [records.TRIAL, records.TRIAL_OBJECT]

    finished = tmp_path / "finished"
    shutil.copytree(tmp_path / "resumed", finished)
    as_earlier_schema(finished)                               # its kept identity, as the earlier schema wrote it
    (finished / CHECKPOINT).unlink()
    with caplog.at_level(logging.INFO, logger="cpg_lab"):
        result = experiment.run_experiment(compose_config(overrides), finished)
    assert "is finished (result.json): skipped" in caplog.text and "another config" not in caplog.text
    assert result == RunFolder(tmp_path / "resumed").read_result()


@pytest.mark.parametrize("run", [
    "analysis/reference/paper_grid/paper_icub/cpg=H,object=sphere_small,seed=0",
    "analysis/reference/paper_grid/paper_dlr/cpg=C,object=cube_large,seed=3",
    "analysis/reference/paper_grid_mujoco/paper_dlr_mujoco/cpg=C,object=cube_large,seed=1",
    "analysis/reference/paper_grid_mujoco/paper_icub_mujoco/cpg=S,object=sphere_medium,seed=4",
    "results/reward_unit/reward_unit/cpg=H,hand=icub,object=sphere_small,seed=0,task.reward_unit=turn",
])
def test_a_committed_runs_identity_made_before_the_engine_nodes_is_todays(run):
    """PyBullet's hand.substeps and controller.solver_iterations, MuJoCo's physics.<key>, as the runs
    kept them, are today's physics.pybullet / physics.mujoco: the same command finds them the same run."""
    folder = ROOT / run
    kept = (folder / FIRST_HYDRA / IDENTITY).read_text()
    assert "substeps" in kept.split("physics:")[0] or "timestep" in kept           # made before the move
    overrides = [o for o in yaml.safe_load((folder / ".hydra" / "overrides.yaml").read_text())
                 if not o.startswith(("hydra.", "paths."))]
    if yaml.safe_load(kept)["task"]["reward_unit"] == "rad":                       # the paper grids' unit
        overrides.append("task.reward_unit=rad")
    assert experiment.same_identity(kept, identity_of(overrides))


def test_only_the_runs_own_hand_in_an_engines_table_decides_its_identity():
    me = identity_of(["hand=icub"])
    assert identity_of(["hand=icub", "physics.pybullet.substeps.dlr=3"]) == me
    assert identity_of(["hand=icub", "physics.pybullet.substeps.icub=8"]) != me
    mj = identity_of(["hand=icub", "physics=mujoco"])
    assert identity_of(["hand=icub", "physics=mujoco", "physics.mujoco.timestep.dlr=0.01"]) == mj
