"""scripts/finger_probe.py: random rhythms on the real simulation, one finger parked."""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytestmark = pytest.mark.slow  # real runs of run.py / the physics: `pytest -m "not slow"` skips them

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("finger_probe", ROOT / "scripts" / "finger_probe.py")
fp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fp)


def test_rhythm_and_parked_dofs():
    t = np.arange(300) * 0.01
    p = {"nu": 2.0, "R.FE_I": 0.4, "C.FE_I": 1.0, "phi.FE_I": 0.0, "R.AA_I": 0.2, "C.AA_I": -2.0, "phi.AA_I": 1.0}
    o = fp.outs(p, t)
    assert o.shape == (300, 4)
    assert np.allclose(o[:, 0], 0.4 * (1 + np.cos(2 * math.pi * 2.0 * t)))      # peaks 0.8 at t = 0, 0.5 s
    assert o[0, 0] == 0.8 and o[25, 0] == 0.0
    assert (o[:, 1] == 0).all()                 # R (C + cos) < 0 everywhere: clipped to 0
    assert (o[:, 2:] == 0).all()                # the thumb's DOFs are parked


def test_probe_cell_parks_a_finger_and_repeats_itself():
    a = fp.probe("icub", "sphere_small", samples=3, top=1, added=2, seed=4)
    assert a.groupby("condition", sort=False).size().to_dict() == {"index": 3, "thumb": 3, "index+thumb": 2}
    index = a[a["condition"] == "index"]
    thumb = a[a["condition"] == "thumb"]
    assert (index[["contact.thumb", "contact.both"]] == 0).all().all()   # the parked thumb stays off
    assert (thumb[["contact.index", "contact.both"]] == 0).all().all()
    added = a[a["condition"] == "index+thumb"]
    best = index.loc[index["reward"].idxmax()]
    assert (added["base"] == best["sample"]).all() and (added["nu"] == best["nu"]).all()
    assert (added["R.FE_I"] == best["R.FE_I"]).all() and added["R.FE_T"].notna().all()
    b = fp.probe("icub", "sphere_small", samples=3, top=1, added=2, seed=4)
    pd.testing.assert_frame_equal(a, b)                                   # same seed, same numbers
    s = fp.summary(a)
    assert list(s["condition"]) == ["index", "thumb", "index+thumb"]
    assert s.loc[0, "best"] == index["reward"].max()
    assert s.loc[2, "best_gain"] == (added["reward"] / best["reward"]).max()


