"""analysis/size_law.py on synthetic rollouts whose answers are known before: a finger that turns an object
without slip, strokes of a known count, a coast of a known share, exponents of a known power law; and
its bookkeeping on a committed rollout."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis import size_law as sl
from cpg_lab.records import CONTACT, OBJECT_ANGLE, dof_column, force_column, tip_column

from conftest import ROOT

DT, STEPS = 0.01, 300


def rolling_finger(radius: float, strokes: int, sweep: float, force: float = 2.0) -> pd.DataFrame:
    """A tip on the object's surface (radius r) that turns it `sweep` rad a stroke without slip: of each
    stroke's steps the first half touch and turn the object with the tip, the second half are lifted 1 cm
    off the surface; the index's desired angle rises through its mean at each stroke's start."""
    per = STEPS // strokes
    on = per // 2
    j = np.arange(STEPS) % per                          # the step within its stroke
    k = np.arange(STEPS) // per                         # the stroke
    pushing = j < on
    turned = np.where(pushing, j / (on - 1), 1.0)       # of this stroke's sweep, so far
    angle = sweep * (k + turned)
    tip_angle = angle                                   # the tip rides the surface; off, it is 1 cm out
    tip_r = np.where(pushing, radius, radius + 0.01)
    return pd.DataFrame({OBJECT_ANGLE: angle, CONTACT: pushing.astype(int),
                         tip_column("index", "x"): tip_r * np.cos(tip_angle),
                         tip_column("index", "y"): tip_r * np.sin(tip_angle),
                         tip_column("index", "z"): np.zeros(STEPS), force_column("index"): np.where(pushing, force, 0.0),
                         dof_column("q_des", "FE_I"): np.sin(2 * math.pi * (j - 0.5) / per)})


@pytest.mark.parametrize("strokes", [6, 12, 17])
def test_strokes_are_the_index_cycles(strokes):
    t = np.arange(STEPS) * DT
    q = 0.8 - 0.5 * np.cos(2 * math.pi * strokes * t / (STEPS * DT) + 0.7)
    assert sl.index_strokes(q) == strokes


@pytest.mark.parametrize("radius", [0.015, 0.028, 0.05])
def test_a_finger_that_rolls_the_object_without_slip_transmits_one(radius):
    ro = rolling_finger(radius, strokes=10, sweep=0.4)
    law = sl.law_terms(ro, radius, mu=1.0, hinge_torque=0.01)
    assert law["strokes"] == 10
    assert law["transmission"] == pytest.approx(1.0, abs=2e-3)        # chords of 0.027 rad arcs: 1 + 3e-5
    assert law["travel_per_stroke"] == pytest.approx(0.4 * radius, rel=2e-3)
    assert law["coast_share"] == 0.0 and law["lever_m"] == pytest.approx(radius)
    assert law["grip"] == pytest.approx(1.0 * 2.0 / (0.01 / radius))



def test_the_exponent_of_a_power_law_is_found_with_one_level_per_shape_and_cpg():
    rng = np.random.default_rng(0)
    rows = [{"shape": s, "cpg": c, "radius_m": r, "seed": k}
            for s in ("sphere", "cube") for c in ("C", "H") for r in (0.02, 0.028, 0.036) for k in range(5)]
    d = pd.DataFrame(rows)
    level = d["shape"].map({"sphere": 3.0, "cube": 0.5}) * d["cpg"].map({"C": 1.0, "H": 4.0})
    d["exact"] = level * d["radius_m"] ** -1.0
    d["noisy"] = d["exact"] * np.exp(rng.normal(0, 0.1, len(d)))
    exact = sl.size_exponent(d, "exact")
    assert exact["b"] == pytest.approx(-1.0) and exact["high"] - exact["low"] < 1e-9
    noisy = sl.size_exponent(d, "noisy")
    assert noisy["low"] < -1.0 < noisy["high"] and noisy["high"] - noisy["low"] < 0.6
    assert noisy["n"] == len(d)
    pooled = sl.size_exponent(d, "noisy", levels=("seed",))            # wrong levels: the spread swamps b
    assert pooled["high"] - pooled["low"] > noisy["high"] - noisy["low"]


def test_grids_in_two_reward_units_on_one_engine_are_never_pooled():
    """A grid in turns beside the same grid in rad: one exponent each, as each follows its own power law;
    pooled, the two levels would read as neither."""
    rows = [{"engine": "mujoco", "reward_unit": unit, "hand": hand, "opposition": thumb, "shape": s, "cpg": "C",
             "radius_m": r, "size": z, "seed": 0, "final_reward": r ** b}
            for hand, thumb in (("icub", "active"), ("dlr", "fixed"))
            for unit, b in (("rad", -1.0), ("turn", 0.5)) for s in ("sphere", "cube")
            for z, r in (("small", 0.028), ("medium", 0.032), ("large", 0.036))]
    table = sl.exponent_table(pd.DataFrame(rows), values=("final_reward",)).set_index(["engine", "hand"])
    assert table.loc[("mujoco, reward in rad", "icub"), "b"] == pytest.approx(-1.0)
    assert table.loc[("mujoco, reward in turn", "dlr"), "b"] == pytest.approx(0.5)
    assert len(table) == 4                                 # a hand's own thumb does not split it again
    one_unit = sl.exponent_table(pd.DataFrame(rows[:6]), values=("final_reward",))
    assert list(one_unit["engine"]) == ["mujoco"]          # a key that does not vary is not named


def test_a_committed_rollouts_rotation_is_its_index_pushed_thumb_alone_and_coast_parts():
    run = ROOT / "results" / "paper_grid_rad" / "paper_icub" / "cpg=H,object=sphere_small,seed=0"
    ro = pd.read_parquet(sorted((run / "rollouts").glob("trial_*.parquet"))[-1])
    law = sl.law_terms(ro, 0.028, mu=1.0, hinge_torque=0.01)
    angle, contact = ro[OBJECT_ANGLE].to_numpy(), ro[CONTACT].to_numpy().astype(int)
    sense = np.sign(angle[-1] - angle[0])
    step = sense * np.diff(angle)
    thumb_alone, none = step[contact[1:] == 2].sum(), step[contact[1:] == 0].sum()
    assert law["strokes"] * law["rotation_per_stroke"] + thumb_alone + none == pytest.approx(law["rotation"], abs=1e-9)
    assert 0 < law["strokes"] <= 18 + 1   # ν is at most 6 Hz over the 3 s trial


def test_the_papers_exponents_fall_with_size_on_both_hands():
    table = sl.paper_exponents().set_index("hand")
    assert (table["high"] < 0).all() and len(table) == 2


def section(text: str, title: str) -> str:
    start = text.index(title)
    return text[start:text.index("\n### ", start + 1)]


@pytest.mark.parametrize("table, values", [
    ("exponents.md", ("final_reward", "strokes", "rotation_per_stroke", "travel_per_stroke", "transmission")),
    ("probe_pybullet.md", ("rotation", "rotation_per_stroke", "transmission")),
    ("probe_mujoco.md", ("rotation", "rotation_per_stroke", "transmission"))])
def test_the_docs_exponents_are_the_committed_tables(table, values):
    text = (ROOT / "docs" / "reproduction.md").read_text()
    doc = (section(text, "### What turns the object") + section(text, "### The size law in turns")).replace("−", "-")
    rows = [r.split("|")[1:-1] for r in (ROOT / "results" / "size_law" / table).read_text().splitlines()[2:]]
    checked = 0
    for engine, hand, value, b, *_ in (map(str.strip, r) for r in rows):
        if value in values and not (table != "exponents.md" and hand == "dlr" and value != "rotation_per_stroke"):
            assert b in doc, f"{table}: {engine} {hand} {value} {b} is not in docs/reproduction.md"
            checked += 1
    assert checked >= 2 * len(values) - 2
