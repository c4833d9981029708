"""Committed run folders are on today's schema (scripts/migrate_runs.py rewrote those of earlier ones,
once), and the migration turns a folder as an earlier schema wrote it into today's, reading the same:
`task.max_size` → `learner.input.max_size`, `controller.name` dropped, PyBullet's `hand.substeps` and
`controller.solver_iterations` under `physics.pybullet`, a config without `task.reward_unit` in rad,
trials.parquet's `object` → `trial_object`."""
from __future__ import annotations

import copy
import importlib.util
import shutil

import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml
from omegaconf import OmegaConf

from analysis.downsample import restore_launch_files
from conftest import ROOT, compose_config
from cpg_lab import records
from cpg_lab.app import experiment
from cpg_lab.app.outputs import FIRST_HYDRA, IDENTITY
from cpg_lab.config.schema import with_defaults

COMMITTED = [ROOT / "results"]
RAD_RUN = ROOT / "results/paper_grid_rad/paper_icub/cpg=H,object=sphere_small,seed=0"
_spec = importlib.util.spec_from_file_location("migrate_runs", ROOT / "scripts" / "migrate_runs.py")
migrate = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(migrate)


def test_every_committed_run_is_on_todays_schema():
    assert migrate.main(["--check", *map(str, COMMITTED)]) == 0
    for d in migrate.find_run_dirs(COMMITTED):
        saved = yaml.safe_load((d / records.HYDRA / "config.yaml").read_text())
        with_defaults(saved)                                   # no key today's schema lacks
        assert "object" not in pq.read_schema(d / records.TRIALS).names


def earlier(plain: dict) -> dict:
    """A config of today's schema (a PyBullet run in rad) as the earlier schema wrote it."""
    old = copy.deepcopy(plain)
    hand = old["hand"]["name"]
    old["task"]["max_size"] = old["learner"]["input"].pop("max_size")
    if not old["learner"]["input"]:
        del old["learner"]["input"]
    assert old["task"].pop("reward_unit") == "rad"
    old["controller"] = {"name": "pd", **old["controller"],
                         "solver_iterations": old["physics"]["pybullet"]["solver_iterations"]}
    old["hand"]["substeps"] = old["physics"]["pybullet"]["substeps"][hand]
    del old["physics"]["pybullet"]
    return old


def as_earlier_schema(folder) -> None:
    for name, sort_keys in [(f"{records.HYDRA}/config.yaml", False), (f"{FIRST_HYDRA}/config.yaml", False),
                            (f"{FIRST_HYDRA}/{IDENTITY}", True)]:
        plain = yaml.safe_load((folder / name).read_text())
        (folder / name).write_text(OmegaConf.to_yaml(OmegaConf.create(earlier(plain)), sort_keys=sort_keys))
    trials = pd.read_parquet(folder / records.TRIALS)
    trials.rename(columns={records.TRIAL_OBJECT: "object"}).to_parquet(folder / records.TRIALS, index=False)


def test_the_migration_turns_an_earlier_schemas_folder_into_todays_reading_the_same(tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(RAD_RUN, folder)
    restore_launch_files(folder)                    # the run folder as restored from its committed copy
    as_earlier_schema(folder)
    with pytest.raises(Exception):
        with_defaults(yaml.safe_load((folder / records.HYDRA / "config.yaml").read_text()))   # not today's
    assert len(migrate.migrate_run(folder, write=False)) == 4
    assert migrate.main(["--check", str(tmp_path)]) == 1
    assert sorted(migrate.migrate_run(folder)) == sorted([*migrate.CONFIGS, migrate.IDENTITY, records.TRIALS])
    assert migrate.migrate_run(folder) == []                                          # once is enough
    before, after = records.read_run(RAD_RUN), records.read_run(folder)
    assert after.settings == before.settings and after.result == before.result
    pd.testing.assert_frame_equal(after.trials, before.trials, check_exact=True)
    kept = (folder / FIRST_HYDRA / IDENTITY).read_text()
    assert kept == (RAD_RUN / FIRST_HYDRA / IDENTITY).read_text()                    # byte for byte


def test_a_missing_folder_is_one_line_and_nothing_is_touched(tmp_path, capsys):
    assert migrate.main([str(tmp_path / "nowhere")]) == 2
    assert capsys.readouterr().err.strip().count("\n") == 0


def identity_of(overrides=()) -> str:
    return experiment.identity(experiment.prepare_config(compose_config(overrides)))


@pytest.mark.parametrize("run", [
    "results/paper_grid_rad/paper_icub/cpg=H,object=sphere_small,seed=0",
    "results/paper_grid_rad/paper_dlr/cpg=C,object=cube_large,seed=3",
    "results/paper_grid_rad_mujoco/paper_dlr_mujoco/cpg=C,object=cube_large,seed=1",
    "results/paper_grid_rad_mujoco/paper_icub_mujoco/cpg=S,object=sphere_medium,seed=4",
    "results/reward_unit/reward_unit/cpg=H,hand=icub,object=sphere_small,seed=0,task.reward_unit=turn",
])
def test_a_committed_runs_identity_is_what_its_command_composes_today(run):
    """The same command (its overrides; the paper grids' unit, rad, named) finds it the same run."""
    folder = ROOT / run
    kept = (folder / FIRST_HYDRA / IDENTITY).read_text()
    overrides = [o for o in yaml.safe_load((folder / records.HYDRA / "overrides.yaml").read_text())
                 if not o.startswith(("hydra.", "paths."))]
    if yaml.safe_load(kept)["task"]["reward_unit"] == "rad":
        overrides.append("task.reward_unit=rad")
    assert experiment.same_identity(kept, identity_of(overrides))
    assert not experiment.same_identity(kept, identity_of([*overrides, "seed=99"]))


def test_only_the_runs_own_hand_in_an_engines_table_decides_its_identity():
    me = identity_of(["hand=icub"])
    assert identity_of(["hand=icub", "physics.pybullet.substeps.dlr=3"]) == me
    assert identity_of(["hand=icub", "physics.pybullet.substeps.icub=8"]) != me
    mj = identity_of(["hand=icub", "physics=mujoco"])
    assert identity_of(["hand=icub", "physics=mujoco", "physics.mujoco.timestep.dlr=0.01"]) == mj
