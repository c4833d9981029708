"""Learning across objects (docs/analysis.md): one network trained on several objects
(``+experiment=across_objects``), one object held out, against per-object training.

    t = held_out_table(runs)          # a row per curriculum run (+ the matching per-object run)
    s = held_out_summary(t)           # mean ± std over seeds
    d = eval_curve_data(runs, "icub") # reward_eval.<object> over trials, mean over seeds
    # drawn by analysis/figures/across_objects.py: plot_held_out(s, "icub", t), plot_eval_curves(d, "icub")

- A **curriculum run** is one whose config has two or more ``curriculum.objects``; the loader
  flags it (``runs.runs.curriculum``, ``held_out``, ``trained_on``; its ``object`` key is
  ``"curriculum"``, shape/size ``"mixed"``) and the ordinary tables and curves leave it out.
- **Held-out reward**: result.json's ``final_reward_eval_by_object[held_out]`` (noise-free, at the
  last trial); **trained mean**: the mean of that dict over ``trained_on`` (= result.json's
  ``final_reward_eval``). An unfinished run has no result.json: both are read from its last
  evaluation row of trials.parquet (``eval_trial`` says which); it is listed but not summarised.
- **Per-object match**: a finished per-object run of the held-out object with the same hand, CPG,
  learner, seed, hand scale, opposition and number of trials, and the same ``hand``, ``cpg``,
  ``learner``, ``controller`` and ``task`` config sections (so e.g. a run with other
  ``task.steps`` is no match). Its ``final_reward_eval`` (result.json, noise-free, last trial) and
  ``final_reward`` (mean training reward over the last 5% of trials, as the final-reward table).
  Several matches: the first loaded (``n_matches`` counts them). ``gap`` = held-out − per-object
  noise-free reward, per seed.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from cpg_lab.records import REWARD_EVAL, TRIAL, reward_eval_column

from .keys import SPLIT_KEYS, cpg_sort_key
from .loading import Runs
from .selection import band_over_seeds, hand_order

MATCH_SECTIONS = ("hand", "cpg", "learner", "controller", "task")
GROUP = ["hand", "cpg", *SPLIT_KEYS, "held_out", "trials"]     # a summary row
COLUMNS = ["run", "hand", "cpg", *SPLIT_KEYS, "seed", "trials", "finished", "held_out", "eval_trial",
           "held_out_reward_eval", "trained_reward_eval", "n_trained", "final_reward",
           "per_object_run", "n_matches", "per_object_reward_eval", "per_object_final_reward", "gap"]
SUMMARY_COLUMNS = [*GROUP, "n", "n_unfinished", "seeds", "held_out_mean", "held_out_std",
                   "trained_mean", "trained_std", "n_matched", "per_object_mean", "per_object_std",
                   "per_object_final_mean", "per_object_final_std", "gap_mean", "gap_std"]
ACROSS, PER_OBJECT = "trained across objects", "per-object training"
EVAL_PREFIX = reward_eval_column("")   # trials.parquet: reward_eval.<object>, a run on several objects


def is_curriculum(runs) -> pd.Series:
    r = runs.runs if isinstance(runs, Runs) else runs
    if "curriculum" not in r.columns:
        return pd.Series(False, index=r.index)
    return r["curriculum"].fillna(False).astype(bool)


def split_runs(runs: Runs) -> tuple[Runs, Runs]:
    """(per-object runs, curriculum runs); the first is ``runs`` itself when there is no
    curriculum run."""
    cur = is_curriculum(runs)
    if not cur.any():
        return runs, runs.select(cur)
    return runs.select(~cur), runs.select(cur)


def same_value(a, b) -> bool:
    """a == b, NaN equal to NaN (a split key's level)."""
    try:
        if pd.isna(a) and pd.isna(b):
            return True
    except (TypeError, ValueError):
        pass
    return a == b


def _last_eval(trials: pd.DataFrame) -> tuple[float, dict]:
    """(trial, {object: reward}) of the last evaluation row (``reward_eval.<object>`` columns)."""
    cols = [c for c in trials.columns if c.startswith(EVAL_PREFIX)]
    if not cols:
        return math.nan, {}
    ev = trials.dropna(subset=cols, how="all")
    if ev.empty:
        return math.nan, {}
    last = ev.iloc[-1]
    return float(last[TRIAL]), {c[len(EVAL_PREFIX):]: float(last[c]) for c in cols
                                  if pd.notna(last[c])}


def _section(runs: Runs, run: str, key: str):
    return (runs.configs.get(run) or {}).get(key)


def per_object_matches(runs: Runs, cur: pd.Series, plain: pd.DataFrame | None = None) -> pd.DataFrame:
    """The finished per-object runs of ``cur``'s held-out object trained as ``cur`` was (same
    hand, CPG, learner, scale, opposition, seed, trials; same MATCH_SECTIONS of the config)."""
    if plain is None:
        r = runs.runs
        plain = r[~is_curriculum(r) & r["finished"]]
    keys = ("hand", "cpg", *SPLIT_KEYS, "seed", "trials_planned")
    ok = [p["object"] == cur["held_out"] and all(same_value(p[k], cur[k]) for k in keys)
          and all(_section(runs, p["run"], s) == _section(runs, cur["run"], s) for s in MATCH_SECTIONS)
          for _, p in plain.iterrows()]
    return plain[np.array(ok, dtype=bool)] if len(plain) else plain


def held_out_table(runs: Runs) -> pd.DataFrame:
    """A row per curriculum run: its held-out object's noise-free reward at the end, the mean over
    the trained objects, and the matching per-object run's numbers (module doc)."""
    r = runs.runs
    cur = r[is_curriculum(r)]
    plain = r[~is_curriculum(r) & r["finished"]]
    rows = []
    for _, e in cur.iterrows():
        sub = runs.trials[runs.trials["run"] == e["run"]]
        res = runs.results.get(e["run"], {}) if e["finished"] else {}
        by_obj = res.get("final_reward_eval_by_object")
        if isinstance(by_obj, dict) and by_obj:
            eval_trial = float(res.get("trials", e["n_trials"])) - 1
        else:
            eval_trial, by_obj = _last_eval(sub)
        trained = res.get("trained_on") or (e["trained_on"] or "").split()
        held = e["held_out"] if isinstance(e["held_out"], str) else None
        tvals = [by_obj[n] for n in trained if n in by_obj]
        trials = int(e["trials_planned"]) if pd.notna(e["trials_planned"]) else int(e["n_trials"])
        row = {"run": e["run"], "hand": e["hand"], "cpg": e["cpg"], **{k: e[k] for k in SPLIT_KEYS},
               "seed": e["seed"], "trials": trials, "finished": bool(e["finished"]), "held_out": held,
               "eval_trial": eval_trial,
               "held_out_reward_eval": float(by_obj[held]) if held in by_obj else np.nan,
               "trained_reward_eval": float(np.mean(tvals)) if tvals else np.nan,
               "n_trained": len(trained), "final_reward": e["final_reward"],
               "per_object_run": None, "n_matches": 0, "per_object_reward_eval": np.nan,
               "per_object_final_reward": np.nan}
        if held is not None:
            m = per_object_matches(runs, e, plain)
            if len(m):
                p = m.iloc[0]
                pres = runs.results.get(p["run"], {})
                pe = pres.get("final_reward_eval", p.get("result.final_reward_eval", np.nan))
                row.update(per_object_run=p["run"], n_matches=len(m),
                           per_object_reward_eval=float(pe) if pe is not None else np.nan,
                           per_object_final_reward=float(p["final_reward"]))
        row["gap"] = row["held_out_reward_eval"] - row["per_object_reward_eval"]
        rows.append(row)
    return pd.DataFrame(rows, columns=COLUMNS)


def _ms(v) -> tuple[float, float]:
    v = np.asarray(v, dtype=float)
    v = v[np.isfinite(v)]
    return (float(v.mean()) if len(v) else np.nan, float(v.std(ddof=1)) if len(v) > 1 else np.nan)


def held_out_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per hand × CPG × learner × scale × opposition × held-out object × trials: mean ± std over
    the finished curriculum runs' seeds (``n``; unfinished counted in ``n_unfinished``); the
    per-object numbers over the matched seeds (``n_matched``); ``gap`` paired per seed."""
    if table.empty:
        return pd.DataFrame(columns=SUMMARY_COLUMNS)
    rows = []
    for key, g in table.groupby(GROUP, sort=False, dropna=False):
        fin = g[g["finished"]]
        matched = fin[fin["per_object_run"].notna()]
        row = dict(zip(GROUP, key))
        row.update(n=len(fin), n_unfinished=int((~g["finished"]).sum()),
                   seeds=" ".join(str(s) for s in sorted(fin["seed"].dropna().tolist())),
                   n_matched=len(matched))
        for name, col, d in (("held_out", "held_out_reward_eval", fin),
                             ("trained", "trained_reward_eval", fin),
                             ("per_object", "per_object_reward_eval", matched),
                             ("per_object_final", "per_object_final_reward", matched),
                             ("gap", "gap", matched)):
            row[f"{name}_mean"], row[f"{name}_std"] = _ms(d[col])
        rows.append(row)
    rows.sort(key=lambda e: (*hand_order(e["hand"]), cpg_sort_key(e["cpg"]),
                             str(e["learner"]), str(e["held_out"])))
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


TRAINED_MEAN = "mean (trained)"


def eval_curve_data(runs: Runs, hand, band: str = "std") -> pd.DataFrame:
    """Long frame of the curriculum runs' evaluation rows: per panel (held-out object × CPG ×
    learner × scale × opposition) × series (each ``reward_eval.<object>``, and ``mean (trained)``
    = ``reward_eval``) × trial: mean over seeds, lo/hi (± std or min–max), ``n_seeds``,
    ``is_held_out``. Unfinished runs count with the evaluations they have."""
    cols = ["hand", "held_out", "cpg", *SPLIT_KEYS, "series", "is_held_out", TRIAL, "mean", "lo",
            "hi", "n_seeds"]
    r = runs.runs[is_curriculum(runs.runs) & (runs.runs["hand"] == hand)]
    if r.empty:
        return pd.DataFrame(columns=cols)
    t = runs.trials[runs.trials["run"].isin(set(r["run"]))]
    ecols = [c for c in t.columns if c.startswith(EVAL_PREFIX) and t[c].notna().any()]
    if REWARD_EVAL in t.columns:
        ecols.append(REWARD_EVAL)
    t = t[["run", TRIAL, *ecols]].dropna(subset=ecols, how="all")
    long = t.melt(id_vars=["run", TRIAL], value_vars=ecols, var_name="series", value_name="value")
    long = long.dropna(subset=["value"])
    long["series"] = long["series"].map(lambda c: TRAINED_MEAN if c == REWARD_EVAL
                                        else c[len(EVAL_PREFIX):])
    long["run"] = long["run"].astype(str)
    long = long.merge(r[["run", "hand", "held_out", "cpg", *SPLIT_KEYS]], on="run")
    keys = ["hand", "held_out", "cpg", *SPLIT_KEYS, "series", TRIAL]
    a = band_over_seeds(long, keys, "value", band)
    a["is_held_out"] = a["series"] == a["held_out"]
    return a[cols]
