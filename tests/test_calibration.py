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


def test_the_defaults_are_the_calibrations_and_free_hinge_keeps_the_old_reading():
    default = compose_config([])
    assert default.object.hinge_friction == 0.01 and default.task.reward_unit == "rad"
    assert compose_config(["+experiment=free_hinge"]).object.hinge_friction == 0.0
    across = compose_config(["+experiment=across_objects", "object.hinge_friction=0.003"])
    assert {o.hinge_friction for o in across.curriculum.objects.values()} == {0.003}
