"""The paper's claim 4 (docs/reproduction.md, "The claims, engine by engine"): does CPG-H learn faster than the single CPGs, and do its seeds reach the same
final reward with different gate mixtures (paper §3, Figs 15–18)?

The paper says H "is able to learn quite fast … versus a single CPG" without a measure; we take two,
both from a run's own reward curve, so that one does not depend on where the run ends and the other
does:

- ``trials_to_half``: the trials done when the moving average (``window`` trials) of the reward
  first reaches half of the run's final reward — how soon a run gets halfway to where it ends;
- ``early_reward``: the mean reward over the first ``EARLY_FRACTION`` (20%) of the trials — how much
  a run has already learned while the exploration noise is still high.

A run that *fell*: its final reward below ``FELL_FRACTION`` (10%) of the peak of its moving average —
a run that learned and then lost it (on the free hinge a hand that stops touching the object earns
exactly 0 and the critic's error then points nowhere; docs/reproduction.md). A cell's mean over
seeds hides such a run; ``fallen_runs`` lists them.

Gate mixtures: a CPG-H run's ``final_gates`` are the selector's normalised outputs s_j (Eq 5) averaged
over the last 5% of its trials, like the final reward; between two seeds, the L1 distance of those
vectors (0: the same mixture, 2: disjoint).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from cpg_lab.records import REWARD, TRIAL, gate_column

from .selection import cpg_label, hand_label, moving_average, objects_of
from .keys import SPLIT_KEYS, cpg_key, cpg_sort_key, rows_at, split_groups, split_label, varying_split_keys
from .loading import Runs, final_reward, rows_for_window, trials_per_row
from .markdown import table as markdown_table
from .markdown import write_csv_and_markdown

EARLY_FRACTION = 0.2
HALF = 0.5
FELL_FRACTION = 0.1
GATES = ("S", "M", "C")
SINGLE = ("S", "M", "C")


def trials_to_level(trials_done: np.ndarray, smoothed: np.ndarray, level: float) -> float:
    """The first ``trials_done`` at which ``smoothed`` ≥ ``level``; NaN if it never does.

    A level ≤ 0 is reached at once (a run that ends at or below 0 has nothing to reach)."""
    smoothed = np.asarray(smoothed, dtype=float)
    if not np.isfinite(level) or len(smoothed) == 0:
        return float("nan")
    hit = np.flatnonzero(smoothed >= level) if level > 0 else np.array([0])
    return float(trials_done[hit[0]]) if len(hit) else float("nan")


def fall(trials_done: np.ndarray, smoothed: np.ndarray, final: float,
         fraction: float = FELL_FRACTION) -> tuple[float, float]:
    """(peak, fell_at) of one run's curve: ``peak`` the maximum of ``smoothed``; if the run's ``final``
    reward ends below ``fraction`` × peak (it fell), ``fell_at`` is the ``trials_done`` from which on
    ``smoothed`` stays below that level (the last row, if its last window is just above) — else NaN
    (a run that dipped and recovered did not fall)."""
    smoothed = np.asarray(smoothed, dtype=float)
    if not np.isfinite(smoothed).any():
        return float("nan"), float("nan")
    peak = float(np.nanmax(smoothed))
    level = fraction * peak
    if not (peak > 0 and final < level):
        return peak, float("nan")
    above = np.flatnonzero(smoothed >= level)          # not empty: the peak is above
    return peak, float(trials_done[min(above[-1] + 1, len(smoothed) - 1)])


def early_reward(rewards: np.ndarray, fraction: float = EARLY_FRACTION, trials_in_row=None) -> float:
    """Mean reward over the first ``fraction`` of the trials (weighted like ``final_reward``)."""
    rewards = np.asarray(rewards, dtype=float)[::-1]   # final_reward's last fraction, read backwards
    w = None if trials_in_row is None else np.asarray(trials_in_row, dtype=float)[::-1]
    return final_reward(rewards, fraction, w)


def _trials_done(g: pd.DataFrame) -> np.ndarray:
    w = trials_per_row(g)
    return g[TRIAL].to_numpy(dtype=float) + (1.0 if w is None else w)


def _curve(g: pd.DataFrame, window: int) -> tuple[np.ndarray, np.ndarray]:
    """(trials done, moving average of the reward over ``window`` trials) of one run's trials (the
    loader keeps them in trial order)."""
    return _trials_done(g), moving_average(g[REWARD].to_numpy(dtype=float), rows_for_window(g, window))


def trials_to_reach(trials_of_run: pd.DataFrame, level: float, window: int, n_trials: float) -> float:
    """The trials one run (its rows of trials) takes until its ``window``-trial moving average reaches
    ``level``; a run that never does counts as its length ``n_trials`` (censored: a lower bound)."""
    t = trials_to_level(*_curve(trials_of_run, window), level)
    return t if np.isfinite(t) else float(n_trials)


def run_speed_table(runs: Runs, window: int = 50, early: float = EARLY_FRACTION) -> pd.DataFrame:
    """One row per finished run (not trained across objects): its keys, final reward,
    ``trials_to_half``, ``early_reward``, ``peak_reward`` and ``fell_at`` (``fall``: NaN unless the run
    fell) and, for runs with a selector, ``gate.<j>`` final gates."""
    info = runs.runs.set_index("run")
    rows = []
    for run, g in runs.trials.groupby("run", observed=True, sort=False):
        r = info.loc[run]
        if not bool(r["finished"]) or bool(r.get("curriculum", False)):
            continue
        w = trials_per_row(g)
        fin = float(r["final_reward"])
        done, smoothed = _curve(g, window)
        peak, fell_at = fall(done, smoothed, fin)
        row = {"run": run, **{k: r.get(k) for k in ("hand", "object", "size", "shape", "cpg", "seed",
                                                   *SPLIT_KEYS)},
               "final_reward": fin,
               "trials_to_half": trials_to_level(done, smoothed, HALF * fin),
               "early_reward": early_reward(g[REWARD].to_numpy(dtype=float), early, w),
               "peak_reward": peak, "fell_at": fell_at,
               "n_trials": float(np.sum(w)) if w is not None else float(len(g))}
        for j in GATES:
            c = gate_column(j)
            if c in g.columns and g[c].notna().any():
                row[c] = final_reward(g[c].to_numpy(dtype=float), float(r["final_fraction"]), w)
        rows.append(row)
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    hands = {h: i for i, h in enumerate(runs.hands)}   # iCub first, as in the other tables
    objects = {o: i for i, (o, _size, _shape) in enumerate(objects_of(out))}
    return (out.assign(_h=out["hand"].map(hands), _o=out["object"].map(objects),
                       _c=out["cpg"].map(lambda c: cpg_sort_key(c)[0]))
            .sort_values(["_h", "_o", "_c", "seed"], kind="stable").drop(columns=["_h", "_o", "_c"])
            .reset_index(drop=True))


def speed_summary(runs: Runs, per_run: pd.DataFrame, window: int = 50) -> pd.DataFrame:
    """Per hand × object × CPG × SPLIT_KEYS levels: means over seeds and ``n``; on each block's H row,
    H against the best single CPG (highest mean final reward, ``best_single``):

    - ``common_level``: half of the lower of the two mean final rewards — a level both reach;
    - ``h_trials_to_common`` / ``best_trials_to_common``: trials each takes to reach it (mean over
      seeds; a seed that never does counts as its run's length);
    - ``h_faster``: H reaches it in fewer trials; ``h_earlier``: H's early reward is the higher.

    NaN where the block has no H or no single CPG."""
    if per_run.empty:
        return pd.DataFrame()
    keys = ["hand", "object", "size", "shape", "cpg", *[k for k in SPLIT_KEYS if k in per_run]]
    s = (per_run.groupby(keys, sort=False, dropna=False)
         .agg(final_reward=("final_reward", "mean"), trials_to_half=("trials_to_half", "mean"),
              early_reward=("early_reward", "mean"), early_reward_std=("early_reward", "std"),
              n=("run", "size"),
              seeds=("seed", lambda v: " ".join(str(x) for x in sorted(v.dropna())))).reset_index())
    for c in ("best_single", "common_level", "h_trials_to_common", "best_trials_to_common",
              "h_faster", "h_earlier"):
        s[c] = "" if c == "best_single" else np.nan
    trials = runs.trials.groupby("run", observed=True, sort=False)

    def mean_trials_to(block_runs: pd.DataFrame, level: float) -> float:
        return float(np.mean([trials_to_reach(trials.get_group(r), level, window, n)
                              for r, n in zip(block_runs["run"], block_runs["n_trials"])]))

    block = [k for k in keys if k != "cpg"]
    for lv, b in s.groupby(block, sort=False, dropna=False):
        ck = b["cpg"].map(cpg_key)
        h, single = b[ck == "H"], b[ck.isin(SINGLE)]
        if len(h) != 1 or single.empty:
            continue
        best = single.loc[single["final_reward"].idxmax()]
        level = HALF * min(h["final_reward"].iloc[0], best["final_reward"])
        rr = rows_at(per_run, dict(zip(block, lv)))
        th = mean_trials_to(rr[rr["cpg"] == h["cpg"].iloc[0]], level)
        tb = mean_trials_to(rr[rr["cpg"] == best["cpg"]], level)
        i = h.index[0]
        s.loc[i, ["common_level", "h_trials_to_common", "best_trials_to_common"]] = [level, th, tb]
        s.loc[i, "best_single"] = best["cpg"]
        s.loc[i, "h_faster"] = float(th < tb)
        s.loc[i, "h_earlier"] = float(h["early_reward"].iloc[0] > best["early_reward"])
    return s


def gate_mixtures(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per hand × object (× levels) with a finished CPG-H run: its seeds' final rewards and gate
    vectors and, from two seeds on, the reward's CV (std / mean) and spread ((max − min) / max), the largest L1
    distance between two seeds' gate vectors (``max_gate_distance``) with the pair it is between."""
    cols = [gate_column(j) for j in GATES]
    if per_run.empty or not all(c in per_run for c in cols):
        return pd.DataFrame()
    h = per_run[per_run["cpg"].map(cpg_key) == "H"].dropna(subset=cols)
    keys = ["hand", "object", "size", "shape", *[k for k in SPLIT_KEYS if k in h]]
    rows = []
    for lv, b in h.groupby(keys, sort=False, dropna=False):
        b = b.sort_values("seed")
        g = b[cols].to_numpy(dtype=float)
        pairs = [(float(np.abs(g[a] - g[c]).sum()), a, c) for a, c in combinations(range(len(b)), 2)]
        d, a, c = max(pairs) if pairs else (np.nan, 0, 0)
        fr = b["final_reward"].to_numpy(dtype=float)
        rows.append({**dict(zip(keys, lv)), "n": len(b),
                     "seeds": " ".join(str(x) for x in b["seed"]),
                     "final_rewards": " ".join(f"{x:.2f}" for x in fr),
                     "gates": " | ".join(" ".join(f"{j}{x:.2f}" for j, x in zip(GATES, v)) for v in g),
                     "reward_cv": float(np.std(fr, ddof=1) / np.mean(fr)) if len(fr) > 1 and np.mean(fr) else np.nan,
                     "reward_spread": (float((fr.max() - fr.min()) / fr.max()) if len(fr) > 1 and fr.max() > 0
                                       else np.nan),
                     "max_gate_distance": d,
                     "pair": f"{b['seed'].iloc[a]}–{b['seed'].iloc[c]}" if pairs else ""})
    return pd.DataFrame(rows)


def fallen_runs(per_run: pd.DataFrame) -> pd.DataFrame:
    """The runs of ``run_speed_table`` that fell (``fell_at`` set), with their peak and final reward."""
    if per_run.empty:
        return pd.DataFrame()
    cols = ["run", "hand", "object", "cpg", "seed", *[k for k in SPLIT_KEYS if k in per_run],
            "peak_reward", "final_reward", "fell_at", "n_trials"]
    return per_run.loc[per_run["fell_at"].notna(), cols].reset_index(drop=True)


def _num(v, fmt="{:.0f}") -> str:
    try:
        return fmt.format(v) if np.isfinite(v) else "—"
    except (TypeError, ValueError):
        return "—"


def _per_cpg(o: pd.DataFrame, cpgs, col: str, fmt: str) -> str:
    return " / ".join(_num(o.loc[c, col], fmt) if c in o.index else "—" for c in cpgs)


def to_markdown(summary: pd.DataFrame, mixtures: pd.DataFrame, window: int = 50,
                fallen: pd.DataFrame | None = None) -> str:
    """Per hand (and levels): rows objects; per CPG the early reward and the trials to half its own
    final reward (means over seeds); H against the best single CPG; then the CPG-H gate mixtures and
    the runs that fell (of the summary's finished runs, the sum of its ``n``)."""
    lines = []
    for hand, hh in summary.groupby("hand", sort=False):
        keys = varying_split_keys(hh)
        for levels, h in (split_groups(hh) if keys else [({}, hh)]):
            cpgs = sorted(h["cpg"].map(cpg_key).unique(), key=cpg_sort_key)
            names = "/".join(cpgs)
            lines.append(f"### {hand_label(hand)}" + (f" — {split_label(levels, keys)}" if keys else ""))
            lines.append("")
            rows = []
            nf = ne = nb = 0
            for obj, _size, _shape in objects_of(h):
                o = h[h["object"] == obj]
                o = o.set_index(o["cpg"].map(cpg_key))
                hr = o.loc["H"] if "H" in o.index else None
                best, level, vs, verdict = "—", "—", "—", "—"
                if hr is not None and hr["best_single"]:
                    best, level = cpg_label(hr["best_single"]), _num(hr["common_level"], "{:.1f}")
                    vs = f"{_num(hr['h_trials_to_common'])} vs {_num(hr['best_trials_to_common'])}"
                    f, er = hr["h_faster"], bool(hr["h_earlier"])
                    nb, ne = nb + 1, ne + er
                    nf += bool(f == 1)
                    verdict = f"{'—' if not np.isfinite(f) else 'yes' if f else 'no'} / {'yes' if er else 'no'}"
                n = "/".join(str(int(o.loc[c, "n"])) if c in o.index else "0" for c in cpgs)
                rows.append([obj, _per_cpg(o, cpgs, 'early_reward', '{:.1f}'),
                             _per_cpg(o, cpgs, 'trials_to_half', '{:.0f}'), best, level, vs, verdict, n])
            lines += markdown_table(["object", f"first {EARLY_FRACTION:.0%}, {names}",
                                     f"trials to ½ own final, {names}", "best single", "level",
                                     "trials to it, H vs best single", "H faster / earlier", f"n {names}"], rows)
            if nb:
                lines.append("")
                lines.append(f"CPG-H reaches the common level before the best single CPG on {nf} of {nb} "
                             f"objects, and has the higher reward over the first {EARLY_FRACTION:.0%} of "
                             f"trials on {ne} of {nb}.")
            lines.append("")
    lines.append(f"First {EARLY_FRACTION:.0%}: mean reward over the first {EARLY_FRACTION:.0%} of trials. "
                 f"Trials to ½ own final: trials done when the {window}-trial moving average of the "
                 "reward first reaches half of the run's final reward. Best single: the single CPG with "
                 "the highest mean final reward; level: half of the lower of its and CPG-H's mean final "
                 "rewards; trials to it: mean over seeds. Means over finished seeds (n per CPG).")
    lines.append("")
    if len(mixtures):
        lines.append("### CPG-H gate mixtures across seeds")
        lines.append("")
        lines += markdown_table(
            ["hand", "object", "seeds", "final rewards", "final gates (per seed)", "reward CV", "max gate L1 (seeds)"],
            ([hand_label(m["hand"]), m["object"], m["seeds"], m["final_rewards"], m["gates"],
              _num(m["reward_cv"], "{:.2f}"),
              _num(m["max_gate_distance"], "{:.2f}") + (f" ({m['pair']})" if m["pair"] else "")]
             for _, m in mixtures.iterrows()))
        lines.append("")
        lines.append("Final gates: the selector's s_j (Eq 5) averaged over the last 5% of trials; "
                     "L1 distance between two seeds' gate vectors: 0 = the same mixture, 2 = disjoint.")
        lines.append("")
    n_runs = int(summary["n"].sum()) if "n" in summary else 0
    if fallen is not None and n_runs:
        lines.append("### Runs that fell")
        lines.append("")
        lines.append(f"{len(fallen)} of {n_runs} finished runs ended below {FELL_FRACTION:.0%} of the peak of "
                     f"their {window}-trial moving average" + (":" if len(fallen) else "."))
        if len(fallen):
            lines.append("")
            lines += markdown_table(["hand", "object", "CPG", "seed", "peak", "final", "fell at trial"], (
                [hand_label(f["hand"]), f["object"], cpg_label(f["cpg"]), f["seed"], f"{f['peak_reward']:.1f}",
                 f"{f['final_reward']:.2f}", _num(f["fell_at"])] for _, f in fallen.iterrows()))
        lines.append("")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class SpeedTables:
    """The learning-speed frames: the summary per cell, CPG-H's gate mixtures, the runs that fell, and
    the run_speed_table they were made from (one row per finished run)."""
    summary: pd.DataFrame
    mixtures: pd.DataFrame
    fallen: pd.DataFrame
    per_run: pd.DataFrame


def speed_tables(runs: Runs, window: int = 50) -> SpeedTables | None:
    """SpeedTables of the runs; None without a finished run."""
    per_run = run_speed_table(runs, window)
    if per_run.empty:
        return None
    return SpeedTables(speed_summary(runs, per_run, window), gate_mixtures(per_run), fallen_runs(per_run), per_run)


def draw_learning_speed(runs: Runs, out_dir, window: int = 50) -> list:
    """[(name, files, data)]: the files of write_learning_speed; nothing without a finished run."""
    speed = speed_tables(runs, window)
    return [] if speed is None else write_learning_speed(speed, out_dir, window)


def write_learning_speed(speed: SpeedTables, out_dir, window: int = 50) -> list:
    """[(name, files, data)] — learning_speed.{csv,md} (the summary and, in the Markdown, the gate
    mixtures and the runs that fell), gate_mixtures.csv (if any) and fallen_runs.csv."""
    summary, mixtures, fallen = speed.summary, speed.mixtures, speed.fallen
    md = to_markdown(summary, mixtures, window, fallen)
    out = [("learning_speed", write_csv_and_markdown(summary, out_dir, "learning_speed", md), summary)]
    if len(mixtures):
        csv = Path(out_dir) / "gate_mixtures.csv"
        mixtures.to_csv(csv, index=False, float_format="%.4f")
        out.append(("gate_mixtures", [csv], mixtures))
    csv = Path(out_dir) / "fallen_runs.csv"
    fallen.to_csv(csv, index=False, float_format="%.4f")
    out.append(("fallen_runs", [csv], fallen))
    return out
