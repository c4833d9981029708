"""Measures of the noise-free rollouts that the claims read (cpg_lab/records.py's columns): who
touches the object and whether index and thumb take turns (finger use), and each joint's rhythm
(centre, amplitude, frequency). Data frames only; figures/rollouts.py draws the rollouts."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cpg_lab.records import CONTACT, CONTACT_STATES, STEP, TIME, contact_fractions, dof_column

from .keys import SPLIT_KEYS
from .loading import SLOTS, Runs


def rollout_time(ro: pd.DataFrame, control_dt: float) -> np.ndarray:
    """A rollout's time column (s); from its steps at the run's control step (``control_dt``, the
    loader's column of that name) if it has none."""
    return (ro[TIME] if TIME in ro.columns else ro[STEP] * control_dt).to_numpy()


def finger_alternations(contact: np.ndarray) -> int:
    """How often the touch passes from one finger to the other along a rollout's contact states
    (0 none, 1 index, 2 thumb, 3 both): over the sequence of touching episodes (steps without
    contact dropped, repeats merged), the changes from one finger alone to a state with the other
    (index → thumb or both, thumb → index or both). Both fingers letting go one at a time is no
    alternation; index, thumb, index is two."""
    c = np.asarray(contact, dtype=int)
    c = c[c > 0]
    if len(c) < 2:
        return 0
    c = c[np.r_[True, c[1:] != c[:-1]]]
    a, b = c[:-1], c[1:]
    return int(np.sum((a != 3) & (b != a)))


FINGER_USE_COLUMNS = ["run", "hand", "object", "size", "shape", "cpg", "seed", *SPLIT_KEYS, "rollout_trial",
                      *CONTACT_STATES, "alternations", "duration_s", "alternations_per_s"]


def _last_rollouts(runs: Runs):
    """(run info, its last rollout) of every finished run with a non-empty rollout."""
    r = runs.runs[runs.runs["finished"] & (runs.runs["n_rollouts"] > 0)]
    for _, info in r.iterrows():
        ro = runs.rollout(info["run"])
        if ro is not None and len(ro):
            yield info, ro


def _row_of(info, ro) -> dict:
    return {**{k: info.get(k) for k in ("run", "hand", "object", "size", "shape", "cpg", "seed", *SPLIT_KEYS)},
            "rollout_trial": int(ro["rollout_trial"].iloc[0])}


def finger_use_data(runs: Runs) -> pd.DataFrame:
    """Per finished run with a rollout, its last (noise-free) rollout: the fraction of steps in each
    contact state and ``finger_alternations`` (also per second of the rollout) — who touches the
    object, and whether index and thumb take turns (the paper's reading of Figs 6, 7, 11, 14)."""
    rows = []
    for info, ro in _last_rollouts(runs):
        if CONTACT not in ro.columns:
            continue
        c = ro[CONTACT].to_numpy().astype(int).clip(0, len(CONTACT_STATES) - 1)
        t = rollout_time(ro, info["control_dt"]).astype(float)
        dt = float(np.median(np.diff(t))) if len(t) > 1 else float(info["control_dt"])
        duration = len(c) * dt
        alt = finger_alternations(c)
        rows.append({**_row_of(info, ro),
                     **dict(zip(CONTACT_STATES, contact_fractions(c))),
                     "alternations": alt, "duration_s": duration, "alternations_per_s": alt / duration})
    return pd.DataFrame(rows, columns=FINGER_USE_COLUMNS)


SETTLED_FRACTION = 0.5   # the rhythm is read on a rollout's second half: phases lock in ~200 steps (docs/cpg_and_learner.md)


def mean_upcrossings(x: np.ndarray, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Where ``x`` rises through its own mean: (index of the sample before each crossing, the crossing's
    time, interpolated linearly between that sample and the next). ``t`` defaults to the sample index,
    so the times are then fractional sample positions."""
    x = np.asarray(x, dtype=float)
    t = np.arange(len(x), dtype=float) if t is None else np.asarray(t, dtype=float)
    x = x - np.mean(x)
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    return up, t[up] + (t[up + 1] - t[up]) * (-x[up]) / (x[up + 1] - x[up])


def rhythm(out: np.ndarray, t: np.ndarray) -> tuple[float, float, float]:
    """(centre, amplitude, frequency in Hz) of one CPG output ``out`` (the out vector of Eq. 3, in
    [0, 1] of the joint's range) sampled at times ``t``. The whole cycles lie between its first and
    last upward crossing of its mean (``mean_upcrossings``): frequency = their number over the time
    between those crossings, centre = the mean over them (over all of ``out`` with fewer than two
    crossings, then frequency NaN: no rhythm); amplitude = half the peak-to-peak."""
    out = np.asarray(out, dtype=float)
    amplitude = float(np.ptp(out) / 2)
    up, tc = mean_upcrossings(out, t)
    if len(up) < 2:
        return float(np.mean(out)), amplitude, float("nan")
    return float(np.mean(out[up[0] + 1:up[-1] + 1])), amplitude, float((len(tc) - 1) / (tc[-1] - tc[0]))


JOINT_RHYTHM_COLUMNS = ["run", "hand", "object", "size", "shape", "cpg", "seed", *SPLIT_KEYS, "rollout_trial",
                        "slot", "label", "centre", "amplitude", "frequency_hz"]


def joint_rhythm_data(runs: Runs, settled: float = SETTLED_FRACTION) -> pd.DataFrame:
    """Per finished run with a rollout × DOF slot: ``rhythm`` of the CPG's out on the last part
    (``settled``) of the last (noise-free) rollout — what the paper reads off Figs 9 and 13 (the same
    frequency for every CPG; where each joint's oscillation is centred, as a fraction of its range)."""
    rows = []
    for info, ro in _last_rollouts(runs):
        tail = ro.iloc[int(len(ro) * (1 - settled)):]
        t = rollout_time(tail, info["control_dt"]).astype(float)
        for s in SLOTS:
            if dof_column("out", s) in tail.columns:
                centre, amplitude, freq = rhythm(tail[dof_column("out", s)].to_numpy(), t)
                rows.append({**_row_of(info, ro), "slot": s, "label": slot_label(s, info.get("thumb_opposition")),
                             "centre": centre, "amplitude": amplitude, "frequency_hz": freq})
    return pd.DataFrame(rows, columns=JOINT_RHYTHM_COLUMNS)


def slot_label(slot, opposition=None) -> str:
    if slot == "ROT_T" and opposition:
        return "ROT_T (O_T)" if str(opposition) == "active" else "ROT_T (AA_T)"
    return slot


def period_samples(out: np.ndarray, skip: int = 100) -> float:
    """The period of ``out`` in samples after ``skip`` transient steps: the mean spacing of its
    successive upward crossings of its mean (``mean_upcrossings``); NaN with fewer than two (no rhythm).
    A clip at 1, or a small bump that stays on one side of the mean, adds no crossing: the period holds."""
    _up, tc = mean_upcrossings(np.asarray(out, dtype=float)[skip:])
    return float((tc[-1] - tc[0]) / (len(tc) - 1)) if len(tc) >= 2 else float("nan")


NO_RHYTHM_SAMPLES = 18   # without a rhythm, as many samples as the paper's Table 5 swing


def one_swing(out: np.ndarray, skip: int = 100) -> tuple[np.ndarray, int, int]:
    """One period of ``out`` (``period_samples``, rounded to whole samples) from a peak, after ``skip``
    transient steps. The peak: the highest of the samples that rise above their predecessor within the
    first period (and one sample) after the transient — on a plateau clipped at 1 its first sample — so
    neither a bump inside the cycle nor a start within the plateau is taken for it. Returns (samples,
    start index, index of the minimum within the samples); without a rhythm, NO_RHYTHM_SAMPLES from the
    transient's end."""
    x = np.asarray(out, dtype=float)
    start = min(skip, max(len(x) - 3, 0))
    period = period_samples(x, start)
    if not np.isfinite(period):
        seg = x[start:start + NO_RHYTHM_SAMPLES]
        return seg, start, int(np.argmin(seg)) if len(seg) else 0
    window = np.arange(max(start, 1), min(start + int(np.ceil(period)) + 1, len(x)))
    rising = window[x[window] > x[window - 1]]
    peak = int(rising[np.argmax(x[rising])]) if len(rising) else start
    seg = x[peak:peak + int(round(period))]
    return seg, peak, int(np.argmin(seg))
