"""docs/calibration.md's protocol (scripts/calibrate.py): its rule on known cells, a real small run, and
the defaults it chose in conf/."""
from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cpg_lab.config.compose import compose_config

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("calibrate", ROOT / "scripts" / "calibrate.py")
cal = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cal)


def cells(friction: float, rotations, coasts) -> pd.DataFrame:
    """Trials of every cell of both hands at one friction, each cell the same rotations and coasts."""
    rows = [{"friction": friction, "hand": h, "object": o, "rotation": r, "coast": c}
            for h in ("icub", "dlr") for o in cal.OBJECTS for r, c in zip(rotations, coasts)]
    return pd.DataFrame(rows)


def test_the_rule_takes_the_least_friction_that_meets_both_criteria():
    coasting = cells(0.0, [20.0, 10.0, 0.1], [0.9, 0.8, 0.0])        # turns, but coasts: H2 fails
    touched = cells(1e-2, [3.0, 2.0, 0.1], [0.2, 0.3, 0.9])          # median coast of the turning 0.25
    stuck = cells(3e-2, [1.0, 0.5, 0.1], [0.0, 0.0, 0.0])            # no quarter turn: H1 fails
    c = cal.criteria(pd.concat([coasting, touched, stuck]))
    per = c.groupby("friction")[["H1", "H2"]].all()
    assert per.loc[0.0].tolist() == [True, False] and per.loc[1e-2].tolist() == [True, True]
    assert per.loc[3e-2].tolist() == [False, False]                   # nothing turns: no median coast
    assert c[c.friction == 1e-2].median_coast.eq(0.25).all()
    assert cal.choose(c) == (1e-2, "meets H1 and H2 on every cell")
    assert cal.choose(cal.criteria(pd.concat([coasting, stuck])))[0] == 0.0  # H1's least coast, said so


def test_the_reward_unit_is_nearest_the_papers_scale_on_the_calibration_cell():
    trials = cells(1e-2, [cal.PAPER_SCALE * 2 * math.pi], [0.0])      # exactly the target, in turns
    units = cal.reward_unit(trials, 1e-2).set_index("unit")
    assert units.log_ratio.idxmin() == "turn" and units.loc["turn", "log_ratio"] == pytest.approx(0.0)


@pytest.mark.slow
def test_a_small_calibration_runs_for_real_and_resumes(tmp_path):
    args = [sys.executable, str(ROOT / "scripts" / "calibrate.py"), "--hands", "dlr", "--frictions", "0.01",
            "--samples", "2", "--out", str(tmp_path)]
    first = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-2000:]
    trials = pd.read_csv(tmp_path / "trials_dlr_0.01.csv")
    assert len(trials) == 2 * len(cal.OBJECTS) and (trials.friction == 0.01).all()
    assert trials.coast.between(0, 1).all() and (trials.rotation >= 0).all()
    again = subprocess.run(args, capture_output=True, text=True, timeout=600)  # every cell done: nothing to run
    assert again.returncode == 0 and "best" not in again.stderr
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "trials_dlr_0.01.csv"), trials)


def calibrate(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "calibrate.py"), *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_a_tiny_calibration_on_mujoco_runs_for_real_on_pybullets_rhythms(tmp_path):
    """physics=mujoco through --set: MuJoCo's trials of the very rhythms PyBullet's calibration drew,
    the same numbers again in another folder, and a file begun on MuJoCo not continued on PyBullet."""
    pytest.importorskip("mujoco")
    cell = ["--hands", "dlr", "--frictions", "0.01", "--samples", "2"]
    first = calibrate(*cell, "--set", "physics=mujoco", "--out", tmp_path / "a")
    assert first.returncode == 0, first.stderr[-2000:]
    assert first.stdout.startswith("18 index-rhythm trials on mujoco, 9 cells")
    trials = pd.read_csv(tmp_path / "a" / "trials_dlr_0.01.csv")
    assert len(trials) == 18 and (trials.engine == "mujoco").all()
    assert (trials.overrides == "physics=mujoco object.hinge_friction=0.01").all()
    pybullet = cal.read_trials(REFERENCE["pybullet"])
    both = trials.merge(pybullet, on=cal.RHYTHM, suffixes=("", "_pybullet"))
    assert len(both) == 18
    for key in ("nu", "R.FE_I", "C.FE_I", "phi.FE_I", "R.AA_I", "C.AA_I", "phi.AA_I"):
        assert (both[key] == both[f"{key}_pybullet"]).all(), key
    assert (both.rotation != both.rotation_pybullet).any()  # the other engine's contacts, not a copy
    again = calibrate(*cell, "--set", "physics=mujoco", "--out", tmp_path / "b")
    assert again.returncode == 0
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "b" / "trials_dlr_0.01.csv"), trials)
    other = calibrate(*cell, "--out", tmp_path / "a")
    assert other.returncode == 2 and other.stderr.count("\n") == 1, other.stderr
    assert "was begun with --set physics=mujoco, not (none)" in other.stderr
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "a" / "trials_dlr_0.01.csv"), trials)


@pytest.mark.parametrize("args, needle", [
    (["--set", "physics=bullet"], "Could not find 'physics/bullet' Available options in 'physics': mujoco pybullet"),
    (["--set", "physics=mujoco", "object.hinge_friction=0.02"], "object.hinge_friction is the protocol's, set by --frictions"),
    (["--set", "hand=dlr"], "hand is the protocol's, set by --hands"),
    (["--set", "object.hinge_frictio=1"], "object.hinge_frictio: no such key"),
    (["--set", "physics=mujoco", "physics.pybullet.solver_iterations=3"], "physics.pybullet holds pybullet's settings"),
    (["--frictions", "-0.01"], "no friction below 0"),
    (["--against", "results/calibration"], "--against goes with --report"),
    (["--hands", "tiny"], "invalid choice: 'tiny'"),
])
def test_bad_input_is_one_line_and_exit_2(args, needle, capsys):
    try:
        code = cal.main(args)
    except SystemExit as stop:  # argparse's own
        code = stop.code
    err = capsys.readouterr().err
    assert code == 2 and needle in err and err.count("\n") == 1, err


def test_a_report_reads_one_engines_trials(tmp_path):
    assert cal.main(["--report", str(tmp_path)]) == 2  # nothing there
    cells(1e-2, [2.0], [0.1]).assign(engine="mujoco").to_csv(tmp_path / "trials_a.csv", index=False)
    cells(1e-2, [2.0], [0.1]).to_csv(tmp_path / "trials_b.csv", index=False)  # no column: PyBullet's
    with pytest.raises(cal.ConfigError, match="trials of mujoco and pybullet together"):
        cal.read_trials(tmp_path)


def test_the_same_rhythms_on_two_engines_pair_up():
    here = cells(1e-2, [3.0, 1.0, 2.0], [0.0] * 3).assign(sample=lambda d: d.index % 3)
    there = here.assign(rotation=[2.0, 2.0, 0.5] * (len(here) // 3))
    [row] = cal.paired(here, there).to_dict("records")
    # both turn a quarter turn: only the first rhythm of each cell (3.0 / 2.0)
    assert row == {"friction": 1e-2, "rhythms": len(here), "turning": 2 * len(here) // 3,
                   "turning_other": 2 * len(here) // 3, "median_ratio": 1.5}


# Each engine's calibrated hinge, as conf/config.yaml sets it (docs/calibration.md); the reward unit is the
# second protocol's, pooled over both engines (tests/test_calibrate_unit.py checks the default against it).
FRICTION = {"pybullet": 0.01, "mujoco": 0.01}
REFERENCE = {"pybullet": ROOT / "results" / "calibration",
             "mujoco": ROOT / "results" / "calibration_mujoco"}


@pytest.mark.parametrize("engine", sorted(FRICTION))
def test_each_engines_hinge_is_what_its_committed_calibration_chooses(engine):
    """The rule re-applied to the committed trials gives the friction conf/ composes to."""
    trials = cal.read_trials(REFERENCE[engine])
    assert cal.engines(trials) == [engine] and len(trials) == 150 * 18 * len(cal.FRICTIONS)
    friction, why = cal.choose(cal.criteria(trials))
    assert friction == FRICTION[engine] == compose_config([f"physics={engine}"]).object.hinge_friction
    assert why == "meets H1 and H2 on every cell"


@pytest.mark.parametrize("engine", sorted(FRICTION))
def test_what_a_user_states_wins_over_the_engines_calibration(engine):
    """An explicit override, before or after physics=, an experiment, and the curriculum's objects."""
    friction, unit = FRICTION[engine], compose_config([]).task.reward_unit
    default = compose_config([f"physics={engine}"])
    assert (default.physics.engine, default.object.hinge_friction, default.task.reward_unit) == (engine, friction, unit)
    other = next(u for u in ("turn", "rad_per_s") if u != unit)
    for overrides in ([f"physics={engine}", "object.hinge_friction=0.003", f"task.reward_unit={other}"],
                      ["object.hinge_friction=0.003", f"task.reward_unit={other}", f"physics={engine}"]):
        cfg = compose_config(overrides)
        assert (cfg.object.hinge_friction, cfg.task.reward_unit) == (0.003, other)
    assert compose_config([f"physics={engine}", "+experiment=free_hinge"]).object.hinge_friction == 0.0
    assert compose_config(["+experiment=free_hinge", f"physics={engine}"]).object.hinge_friction == 0.0
    assert compose_config([f"physics={engine}", "+experiment=reward_in_rad"]).task.reward_unit == "rad"
    across = compose_config([f"physics={engine}", "+experiment=across_objects"])
    assert {o.hinge_friction for o in across.curriculum.objects.values()} == {friction}
    across = compose_config([f"physics={engine}", "+experiment=across_objects", "object.hinge_friction=0.003"])
    assert {o.hinge_friction for o in across.curriculum.objects.values()} == {0.003}


def test_the_default_engine_is_pybullet_on_its_calibration():
    default = compose_config([])
    assert default.physics.engine == "pybullet"
    assert default.object.hinge_friction == FRICTION["pybullet"]


def test_the_engine_groups_set_no_task_or_object_key():
    """The task's calibrated values are set once, in conf/config.yaml, where a reader of the task looks."""
    import yaml
    for path in sorted((ROOT / "conf" / "physics").glob("*.yaml")):
        assert not {"object", "task"} & set(yaml.safe_load(path.read_text())), path.name
    task = yaml.safe_load((ROOT / "conf" / "config.yaml").read_text())
    assert task["object"]["hinge_friction"] == FRICTION["pybullet"] == FRICTION["mujoco"]
    assert task["task"]["reward_unit"] == compose_config(["physics=mujoco"]).task.reward_unit
