"""What ends at a range bound: the out vector's swing beside the paper's Table 5, number for number, and
the learned CPG parameters pinned at an end of their ranges.

Both read "at a bound" the same way: within ``NEAR_BOUND`` (5%) of the range's width of either end —
for the out vector (Eq 4, in [0, 1] of the joint's range) a sample ≤ 0.05 or ≥ 0.95; for a learned
parameter its learner output y (which maps linearly onto the parameter's range, docs/cpg_and_learner.md)
≤ 0.05 or ≥ 0.95. ``at_0`` / ``at_1`` count the samples exactly at an end (the oscillator's clip).

Table 5 (DLR/HIT II, index PIP, the three spheres) is one swing of out, one period from a peak: per
sphere the paper's 18 samples, and ours from the last (noise-free) rollout of every finished run of the
same cell (``selection.out_vector_cell``: DLR, spheres, CPG-H), one period after the transient
(``measures.one_swing``, as out_vector.csv).

A run's learned parameters: the y of its last rollout (the JSON beside it, noise-free) where it has one;
else the decoded parameters of its last ``final_fraction`` of trials (the mean over them, weighted like
the final reward; noisy trials, so a parameter pinned at an end reads a little inside it), mapped back
onto y by the CPG's ranges. The gates are not CPG parameters and are not counted.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from cpg_lab import records
from cpg_lab.cpg.network import CPGNetwork

from . import paper_values
from .across_objects import is_curriculum
from .keys import SPLIT_KEYS, cpg_sort_key, split_groups, split_label, varying_split_keys
from .loading import FINAL_FRACTION, SLOTS, Runs, final_reward, trials_per_row
from .markdown import table as markdown_table
from .measures import one_swing
from .selection import cpg_label, hand_label, hand_order, objects_of, out_vector_cell

NEAR_BOUND = 0.05
SWING_COLUMNS = ["minimum", "maximum", "samples_per_swing", "near_0", "near_1", "at_0", "at_1"]
TABLE5_COLUMNS = ["object", "size", "shape", "source", *SPLIT_KEYS, "run", "seed", *SWING_COLUMNS]
KINDS = ("nu", "R", "C", "phi")   # the CPG parameters' kinds (cpg_lab/cpg/network.py: <expert>.<kind><index>)
ROLLOUT, FINAL_TRIALS = "last rollout", "final trials"   # where a run's parameters come from


def swing_numbers(samples) -> dict:
    """Of one swing of out (values in [0, 1]): its minimum and maximum, its length, and how many of its
    samples are within NEAR_BOUND of 0 and of 1, and exactly at 0 and at 1."""
    x = np.asarray(samples, dtype=float)
    return {"minimum": float(x.min()), "maximum": float(x.max()), "samples_per_swing": len(x),
            "near_0": int((x <= NEAR_BOUND).sum()), "near_1": int((x >= 1 - NEAR_BOUND).sum()),
            "at_0": int((x <= 0).sum()), "at_1": int((x >= 1).sum())}


def paper_table5_numbers() -> pd.DataFrame:
    """swing_numbers of each sphere's column of the paper's Table 5."""
    t5 = paper_values.table5()
    rows = []
    for col in [c for c in t5.columns if c not in ("sample", "phase")]:
        shape, size = col.split("_", 1)
        rows.append({"object": col, "size": size, "shape": shape, "source": "paper", "run": None, "seed": None,
                     **swing_numbers(t5.sort_values("sample")[col])})
    return pd.DataFrame(rows, columns=TABLE5_COLUMNS)


def table5_comparison(runs: Runs, slot: str = "FE_I", skip: int = 100) -> pd.DataFrame:
    """Per sphere, the paper's Table 5 (``source`` 'paper') beside every finished run of its cell
    (``source`` 'run', one row per seed): swing_numbers of one swing of ``out.<slot>``. The cell's hand
    and CPG in ``attrs``; only the paper's rows when no run of it has a rollout."""
    hand, cpg, cell = out_vector_cell(runs, None, None)
    cell = cell[cell["finished"]]
    rows = []
    for obj, size, shape in objects_of(cell) if len(cell) else []:
        for _, info in cell[cell["object"] == obj].sort_values("seed").iterrows():
            ro = runs.rollout(info["run"])
            if ro is None or records.dof_column("out", slot) not in ro.columns:
                continue
            seg, _start, _imin = one_swing(ro[records.dof_column("out", slot)].to_numpy(), skip)
            rows.append({"object": obj, "size": size, "shape": shape, "source": "run",
                         **{k: info.get(k) for k in SPLIT_KEYS}, "run": info["run"], "seed": info["seed"],
                         **swing_numbers(seg)})
    paper = paper_table5_numbers()
    ours = pd.DataFrame(rows, columns=TABLE5_COLUMNS)
    order = {o: i for i, o in enumerate(paper["object"])}
    t = pd.concat([paper, ours], ignore_index=True) if len(ours) else paper
    # per sphere: the paper's row, then each level's runs (the default level first) seed by seed
    level_of = {r: n for n, (_lv, g) in enumerate(split_groups(ours, varying_split_keys(ours)) if len(ours) else [])
                for r in g["run"]}
    t = (t.assign(_o=t["object"].map(order).fillna(len(order)), _s=(t["source"] != "paper").astype(int),
                  _l=t["run"].map(level_of).fillna(-1))
         .sort_values(["_o", "_s", "_l"], kind="stable").drop(columns=["_o", "_s", "_l"]).reset_index(drop=True))
    t.attrs.update({"hand": hand, "cpg": cpg, "slot": slot})
    return t


def table5_markdown(t: pd.DataFrame) -> str:
    a = t.attrs
    lines = [f"Table 5 number for number: one swing of {records.dof_column('out', a.get('slot', 'FE_I'))} (one period from a peak), "
             f"the paper's (DLR/HIT II, index PIP) beside ours ({hand_label(a.get('hand'))}, "
             f"{cpg_label(a.get('cpg'))}, the last noise-free rollout of each seed).", ""]
    numbers = ["minimum", "maximum", "samples per swing", f"within {NEAR_BOUND:.0%} of 0",
               f"within {NEAR_BOUND:.0%} of 1", "at 0", "at 1"]
    keys = varying_split_keys(t[t["source"] != "paper"])
    rows = []
    for r in t.itertuples():
        level = split_label({k: getattr(r, k) for k in keys}, keys)
        src = "paper" if r.source == "paper" else f"seed {r.seed}" + (f" · {level}" if level else "")
        rows.append([f"{r.size} {r.shape}", src, f"{r.minimum:.2f}", f"{r.maximum:.2f}", r.samples_per_swing,
                     r.near_0, r.near_1, r.at_0, r.at_1])
    lines += markdown_table(["object", "source", *numbers], rows)
    lines += ["", "Over seeds: per sphere and source, the lowest–highest of each number above (the number of "
              "seeds in brackets).", ""]
    lines += markdown_table(["sphere", "source (seeds)", *numbers], (
        [r.size, f"{r.source} ({r.n})", *(_span(getattr(r, f"{c}_lo"), getattr(r, f"{c}_hi"),
                                                ".2f" if c in ("minimum", "maximum") else "d") for c in SWING_COLUMNS)]
        for r in table5_ranges(t).itertuples()))
    return "\n".join(lines) + "\n"


def _span(lo, hi, fmt: str) -> str:
    a, b = format(lo if fmt != "d" else int(lo), fmt), format(hi if fmt != "d" else int(hi), fmt)
    return a if a == b else f"{a}–{b}"


def table5_ranges(t: pd.DataFrame) -> pd.DataFrame:
    """Of table5_comparison's rows, per sphere and source (the paper, or each level of ours — e.g. each
    engine — named by its split label, 'ours' when there is one level): the number of rows ``n`` and
    the lowest and highest of each swing number (``<number>_lo``, ``<number>_hi``), in the table's order."""
    keys = varying_split_keys(t[t["source"] != "paper"])
    source = [("paper" if r["source"] == "paper" else split_label({k: r[k] for k in keys}, keys) or "ours")
              for _, r in t.iterrows()]
    g = t.assign(_source=source).groupby(["object", "_source"], sort=False)
    rows = [{"object": obj, "size": grp["size"].iloc[0], "shape": grp["shape"].iloc[0], "source": src,
             "n": len(grp), **{f"{c}_{end}": f(grp[c]) for c in SWING_COLUMNS
                               for end, f in (("lo", pd.Series.min), ("hi", pd.Series.max))}}
            for (obj, src), grp in g]
    return pd.DataFrame(rows)


def parameter_kind(name: str) -> str:
    """'C.R3' → 'R', 'M.phi12' → 'phi', 'S.nu' → 'nu' (one of KINDS)."""
    m = re.match(r"[^.]+\.(nu|phi|R|C)\d*$", name)
    return m.group(1) if m else name


def learned_parameters(network: CPGNetwork, rollout_y, trials: pd.DataFrame,
                       fraction: float = FINAL_FRACTION) -> tuple[str, dict[str, float]]:
    """(source, {CPG parameter: its learner output y}) of one run: its last rollout's y (``rollout_y``,
    None when the run has no recorded one) or its final trials' decoded parameters mapped onto y by
    ``network.ranges()``. Gates left out; a parameter the trials lack is left out."""
    names = [n for n in network.output_names if not n.startswith(records.gate_column(""))]
    if rollout_y is not None and len(rollout_y) == network.n_outputs:
        y = dict(zip(network.output_names, np.asarray(rollout_y, dtype=float)))
        return ROLLOUT, {n: float(y[n]) for n in names}
    ranges, w = network.ranges(), trials_per_row(trials)
    out = {}
    for n in names:
        if n in trials.columns:
            lo, hi = ranges[n]
            out[n] = (final_reward(trials[n].to_numpy(dtype=float), fraction, w) - lo) / (hi - lo)
    return FINAL_TRIALS, out


def pinned_shares(y: dict[str, float]) -> dict:
    """Of a run's {parameter: y}: how many, and the share within NEAR_BOUND of the low end, of the high
    end, of either; and of either per kind (``share_<kind>``, NaN for a kind the CPG lacks)."""
    v = np.array(list(y.values()), dtype=float)
    low, high = v <= NEAR_BOUND, v >= 1 - NEAR_BOUND
    kinds = np.array([parameter_kind(n) for n in y])
    row = {"n_parameters": len(v), "near_low": float(low.mean()) if len(v) else np.nan,
           "near_high": float(high.mean()) if len(v) else np.nan,
           "pinned": float((low | high).mean()) if len(v) else np.nan}
    for k in KINDS:
        m = kinds == k
        row[f"pinned_{k}"] = float((low | high)[m].mean()) if m.any() else np.nan
    return row


RUN_COLUMNS = ["run", "hand", "object", "cpg", "seed", *SPLIT_KEYS, "source", "n_parameters", "near_low",
               "near_high", "pinned", *[f"pinned_{k}" for k in KINDS]]


def pinned_parameters(runs: Runs) -> pd.DataFrame:
    """One row per finished per-object run: pinned_shares of its learned_parameters. A run whose config
    declares no CPG that can be built (no experts: not a run of cpg_lab's) has none and is left out."""
    r = runs.runs[runs.runs["finished"] & ~is_curriculum(runs)]
    trials = runs.trials.groupby("run", observed=True, sort=False)
    rows = []
    for _, info in r.iterrows():
        settings = runs.configs[info["run"]]   # records.read_settings: defaults filled
        try:
            network = CPGNetwork.from_config(settings["cpg"], SLOTS)
        except ValueError:
            continue
        last = [ro for ro in records.rollouts_of(Path(info["path"])) if ro.object is None][-1:]
        source, y = learned_parameters(network, last[0].y if last else None, trials.get_group(info["run"]),
                                       float(info["final_fraction"]))
        rows.append({**{k: info.get(k) for k in RUN_COLUMNS[:5 + len(SPLIT_KEYS)]}, "source": source,
                     **pinned_shares(y)})
    return pd.DataFrame(rows, columns=RUN_COLUMNS)


def pinned_share_table(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per hand × CPG × SPLIT_KEYS levels: ``n_runs``; the share of their learned parameters pinned at a
    bound (``pinned``, and per kind), at the low and at the high end — the mean over the runs of each
    run's share (the runs of one CPG learn the same parameters: the share of all of theirs); the least
    and most of one run (``pinned_min``, ``pinned_max``); where the parameters came from (``source``)."""
    if per_run.empty:
        return pd.DataFrame()
    keys = ["hand", "cpg", *SPLIT_KEYS]
    rows = []
    shares = ["pinned", "near_low", "near_high", *[f"pinned_{k}" for k in KINDS]]
    for lv, g in per_run.groupby(keys, sort=False, dropna=False):
        n = set(g["n_parameters"])
        rows.append({**dict(zip(keys, lv)), "n_runs": len(g), "n_parameters": n.pop() if len(n) == 1 else np.nan,
                     **{c: float(g[c].mean()) if g[c].notna().any() else np.nan for c in shares},
                     "pinned_min": float(g["pinned"].min()), "pinned_max": float(g["pinned"].max()),
                     "source": " ".join(sorted(set(g["source"])))})
    t = pd.DataFrame(rows)
    return (t.assign(_h=t["hand"].map(hand_order), _c=t["cpg"].map(cpg_sort_key))
            .sort_values(["_h", "_c"], kind="stable").drop(columns=["_h", "_c"]).reset_index(drop=True))
