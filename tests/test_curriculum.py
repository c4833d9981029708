"""Learning across objects: one network on several objects, one held out."""
from __future__ import annotations

import json

import pandas as pd
import pytest

import cpg_lab.app.experiment as experiment
from cpg_lab import records
from conftest import at_trial, compose_config, interrupt
from cpg_lab.app.experiment import run_experiment
from cpg_lab.config.errors import ConfigError

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them

SMALL = ["+experiment=across_objects", "trials=12", "task.steps=40", "eval_every=6", "checkpoint_every=5",
         "curriculum.held_out=cube_medium"]


def test_trains_on_all_but_the_held_out_object_and_evaluates_all(tmp_path):
    result = run_experiment(compose_config(SMALL), tmp_path / "run")
    trials = pd.read_parquet(tmp_path / "run" / "trials.parquet")
    assert len(trials) == 12 and "cube_medium" not in set(trials[records.TRIAL_OBJECT])
    assert trials[records.TRIAL_OBJECT].nunique() > 3  # drawn across objects, not one
    evaluated = trials.dropna(subset=["reward_eval"])
    assert list(evaluated["trial"]) == [0, 5, 11]
    for name in ("cube_medium", "sphere_small", "cylinder_large"):
        assert evaluated[f"reward_eval.{name}"].notna().all()
    assert set(result["final_reward_eval_by_object"]) == {f"{s}_{z}" for s in ("sphere", "cylinder", "cube")
                                                          for z in ("small", "medium", "large")}
    assert result["held_out"] == "cube_medium" and "cube_medium" not in result["trained_on"]
    saved = json.loads((tmp_path / "run" / "result.json").read_text())
    assert saved["final_reward_eval_by_object"]["cube_medium"] == result["final_reward_eval_by_object"]["cube_medium"]
    assert len(list((tmp_path / "run" / "rollouts" / "cube_medium").glob("*.parquet"))) == 2


def test_the_held_out_object_gets_its_own_input_code(tmp_path):
    exp = experiment.Experiment(compose_config(SMALL))
    codes = {name: tuple(x) for name, x in exp.codes.items()}
    assert len(set(codes.values())) == 9
    exp.close()


def test_interrupted_curriculum_resumes_exactly(tmp_path, monkeypatch):
    run_experiment(compose_config(SMALL), tmp_path / "whole")
    at_trial(monkeypatch, 8, interrupt)
    with pytest.raises(KeyboardInterrupt):
        run_experiment(compose_config(SMALL), tmp_path / "cut")
    monkeypatch.undo()
    run_experiment(compose_config(SMALL), tmp_path / "cut")
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "whole" / "trials.parquet"),
                                  pd.read_parquet(tmp_path / "cut" / "trials.parquet"), check_exact=True)


def test_an_unknown_held_out_object_is_named(tmp_path):
    with pytest.raises(ConfigError, match="curriculum.held_out='teapot' is not in curriculum.objects"):
        experiment.Experiment(compose_config([*SMALL, "curriculum.held_out=teapot"]))
