"""Read any set of run folders into tidy pandas frames.

A run folder is any folder holding ``.hydra/config.yaml`` (docs/architecture.md, "Outputs"); each is
read through the output contract, cpg_lab/records.py (its config on today's schema, its trials,
result.json, rollouts). PATHs may be single runs, Hydra sweep folders (numbered job folders), or any
tree of them.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
from omegaconf import DictConfig, OmegaConf

from cpg_lab import records
from cpg_lab.records import DOF_SLOTS as SLOTS  # noqa: F401 - the analysis's name for them
from cpg_lab.records import CONTROL_DT, FINAL_FRACTION, ROWS_COLUMN, STEP, final_reward  # noqa: F401 - re-exported
from cpg_lab.records import FIRST_HYDRA, HYDRA, IDENTITY, ROLLOUTS

from .keys import CURRICULUM_OBJECT, KEYS, SPLIT_DEFAULTS, hand_order, object_dimension_m, size_label


class NoRunsError(RuntimeError):
    """No run folder (.hydra/config.yaml) under the given paths."""


_select = records.setting   # (settings, "a.b", default): a run's config value


def _as_float(v, default: float) -> float:
    try:
        return float(v) if v is not None else float(default)
    except (TypeError, ValueError):
        return float("nan")


def find_run_dirs(paths: Iterable[str | os.PathLike]) -> list[Path]:
    """Every folder holding .hydra/config.yaml under ``paths`` (a run is not searched further)."""
    found: list[Path] = []
    seen = set()
    for p in paths:
        p = Path(p)
        if not p.exists():
            continue
        if (p / HYDRA / "config.yaml").is_file():
            dirs = [p]
        else:
            dirs = []
            for root, sub, _files in os.walk(p):
                r = Path(root)
                if (r / HYDRA / "config.yaml").is_file():
                    dirs.append(r)
                    sub[:] = []          # a run folder's insides are not other runs
                    continue
                sub[:] = sorted(d for d in sub if d not in (HYDRA, "figures", ROLLOUTS))
        for d in dirs:
            rp = d.resolve()
            if rp not in seen:
                seen.add(rp)
                found.append(d)

    def order(d: Path):  # numbered Hydra jobs in numeric order
        return [(0, int(x), "") if x.isdigit() else (1, 0, x) for x in d.parts]
    return sorted(found, key=order)


def parse_overrides(items) -> dict[str, str]:
    """Hydra's overrides.yaml list ('a.b=1', '+x=2', '~y') -> {'a.b': '1', 'x': '2', 'y': None}."""
    out: dict[str, str] = {}
    for it in items or []:
        it = str(it)
        key, _, val = it.partition("=")
        key = key.lstrip("+~")
        out[key] = val if _ else None
    return out


def rollout_files(run_dir: Path) -> list[tuple[int, Path]]:
    """(trial, file) of a run's rollouts on its one object (records.rollouts_of), in trial order."""
    return [(r.trial, r.path) for r in records.rollouts_of(run_dir) if r.object is None]


def trials_per_row(trials: pd.DataFrame) -> np.ndarray | None:
    """``trials_in_row`` of downsampled trials (analysis/downsample.py), None for a run's own."""
    return trials[ROWS_COLUMN].to_numpy() if ROWS_COLUMN in trials.columns else None


def rows_for_window(trials: pd.DataFrame, window: int) -> int:
    """A moving-average window of ``window`` trials in rows of ``trials`` (downsampled or not)."""
    w = trials_per_row(trials)
    per_row = float(np.median(w)) if w is not None and len(w) else 1.0
    return max(1, int(round(window / per_row)))


@dataclass
class Runs:
    """Tidy frames over a set of runs.

    ``runs``: one row per run (keys, overrides as ``override.<key>``, ``finished``, ``n_trials``,
    ``final_reward`` = mean reward over the last 5% of its trials, ``result.*`` from result.json).
    ``trials``: one row per run × trial (trials.parquet + keys).
    ``rollouts``: one row per run × rollout step (rollouts/*.parquet + keys + ``rollout_trial``);
    read on first access (it can be large); ``rollout(run, trial)`` reads one.
    """

    runs: pd.DataFrame
    trials: pd.DataFrame
    skipped: list[tuple[str, str]] = field(default_factory=list)
    configs: dict[str, dict] = field(default_factory=dict, repr=False)   # run → its config, defaults filled
    results: dict[str, dict] = field(default_factory=dict, repr=False)   # run → its result.json ({} unfinished)
    _rollouts: pd.DataFrame | None = field(default=None, repr=False)
    _rollout_cache: dict = field(default_factory=dict, repr=False)

    # -- selections --------------------------------------------------------------------------
    @property
    def unfinished(self) -> list[str]:
        return self.runs.loc[~self.runs["finished"], "run"].tolist()

    @property
    def hands(self) -> list[str]:
        return sorted(self.runs["hand"].unique(), key=hand_order)

    def run_info(self, run: str) -> pd.Series:
        return self.runs.set_index("run").loc[run]

    def config(self, run: str) -> DictConfig:
        """The run's composed config (.hydra/config.yaml) on today's schema (records.read_config)."""
        return records.read_config(Path(self.run_info(run)["path"]))

    def rollout_trials(self, run: str) -> list[int]:
        return [t for t, _ in rollout_files(Path(self.run_info(run)["path"]))]

    def rollout(self, run: str, trial: int | None = None) -> pd.DataFrame | None:
        """One rollout of a run (the last one when ``trial`` is None), keys attached; None if absent."""
        files = rollout_files(Path(self.run_info(run)["path"]))
        if not files:
            return None
        if trial is None:
            trial, f = files[-1]
        else:
            f = dict(files).get(int(trial))
            if f is None:
                return None
        key = (run, int(trial))
        if key not in self._rollout_cache:
            try:
                df = pq.read_table(f).to_pandas()
            except Exception as e:
                print(f"analysis: skipped rollout {f}: unreadable ({type(e).__name__}: {e})")
                return None
            info = self.run_info(run)
            df.insert(0, "rollout_trial", int(trial))
            df.insert(0, "run", run)
            for k in KEYS:
                df[k] = info[k]
            self._rollout_cache[key] = df
        return self._rollout_cache[key]

    @property
    def rollouts(self) -> pd.DataFrame:
        if self._rollouts is None:
            parts = []
            for run in self.runs["run"]:
                for tr in self.rollout_trials(run):
                    df = self.rollout(run, tr)
                    if df is not None:
                        parts.append(df)
            self._rollouts = (pd.concat(parts, ignore_index=True) if parts
                              else pd.DataFrame(columns=["run", "rollout_trial", STEP, *KEYS]))
        return self._rollouts

    def select(self, mask) -> "Runs":
        """The runs where ``mask`` (one bool per row of ``runs``) holds, with their trials, configs and
        results (``skipped`` kept as it is)."""
        r = self.runs[np.asarray(mask, dtype=bool)].reset_index(drop=True)
        ids = set(r["run"])
        t = self.trials[self.trials["run"].isin(ids)].reset_index(drop=True)
        return Runs(runs=r, trials=t, skipped=self.skipped,
                    configs={k: v for k, v in self.configs.items() if k in ids},
                    results={k: v for k, v in self.results.items() if k in ids},
                    _rollout_cache=self._rollout_cache)   # keyed by run: a rollout read once serves both

    def subset(self, **where) -> pd.DataFrame:
        """Rows of ``runs`` matching key=value (value may be a list)."""
        m = pd.Series(True, index=self.runs.index)
        for k, v in where.items():
            m &= self.runs[k].isin(v if isinstance(v, (list, tuple, set)) else [v])
        return self.runs[m]


def _read_run(d: Path):
    """-> (info dict, trials frame, config) through records.read_run, or raises ValueError with a
    one-line reason."""
    record = records.read_run(d)
    cfg, trials, result = record.settings, record.trials, record.result

    obj = _select(cfg, "object", {}) or {}
    obj = obj if isinstance(obj, dict) else {}
    # learning across objects (cpg_lab/app/experiment.py): with two or more curriculum objects
    # cfg.object is a placeholder; with one, that object is the one trained on
    cur = _select(cfg, "curriculum.objects", {}) or {}
    cur = cur if isinstance(cur, dict) else {}
    held_out = _select(cfg, "curriculum.held_out", None) if len(cur) > 1 else None
    if len(cur) == 1:
        obj = next(iter(cur.values())) or {}
        obj = {"name": next(iter(cur)), **obj} if isinstance(obj, dict) else {"name": next(iter(cur))}
    elif len(cur) > 1:
        obj = {"name": CURRICULUM_OBJECT, "shape": "mixed", "size": "mixed"}
    size_raw = obj.get("size")
    info = {
        "path": str(d),
        "hand": str(_select(cfg, "hand.name", "unknown")),
        "object": str(obj.get("name", "unknown")),
        "shape": str(obj.get("shape", "unknown")),
        "size": size_label(size_raw),
        "size_m": object_dimension_m(obj, size_raw),
        "height_m": float(obj["height"]) if isinstance(obj.get("height"), (int, float)) else np.nan,
        "cpg": str(_select(cfg, "cpg.name", "unknown")),
        "learner": str(_select(cfg, "learner.name", "unknown")),
        "seed": _select(cfg, "seed", None),
        "thumb_opposition": _select(cfg, "hand.thumb.opposition", None),
        # the split keys, from the config (its schema's defaults where a run lacks them)
        "engine": str(_select(cfg, "physics.engine", None) or SPLIT_DEFAULTS["engine"]),
        "hinge_friction": _as_float(_select(cfg, "object.hinge_friction", None), SPLIT_DEFAULTS["hinge_friction"]),
        "reward_unit": str(_select(cfg, "task.reward_unit", None) or SPLIT_DEFAULTS["reward_unit"]),
        "hand_scale": _as_float(_select(cfg, "hand.scale", None), SPLIT_DEFAULTS["hand_scale"]),
        "opposition": str(_select(cfg, "hand.thumb.opposition", None) or SPLIT_DEFAULTS["opposition"]),
        "hinge_damping": _as_float(_select(cfg, "object.hinge_damping", None), SPLIT_DEFAULTS["hinge_damping"]),
        "initial_phase": str(_select(cfg, "cpg.initial_phase", None) or SPLIT_DEFAULTS["initial_phase"]),
        "friction": _as_float(_select(cfg, "object.friction", None), SPLIT_DEFAULTS["friction"]),
        "trials_planned": _select(cfg, "trials", None),
        "curriculum": len(cur) > 1,
        "held_out": None if held_out is None else str(held_out),
        "trained_on": " ".join(str(n) for n in cur if n != held_out) if len(cur) > 1 else None,
    }
    ov_path = d / HYDRA / "overrides.yaml"
    overrides = {}
    if ov_path.is_file():
        try:
            overrides = parse_overrides(OmegaConf.to_container(OmegaConf.load(ov_path)))
        except Exception:
            overrides = {}
    info["overrides"] = overrides
    info["finished"] = record.finished
    info["result"] = result or {}
    rows = trials_per_row(trials)
    info["n_trials"] = len(trials) if rows is None else int(rows.sum())
    info["final_reward"] = record.final_reward()   # over the run's own final_fraction
    info["final_fraction"] = record.final_fraction
    info["control_dt"] = float(_select(cfg, "controller.control_dt", CONTROL_DT))   # s: a rollout's step
    info["n_rollouts"] = sum(r.object is None for r in record.rollouts)
    return info, trials, cfg


def _run_ids(dirs: list[Path]) -> list[str]:
    """Short unique ids: paths relative to the deepest common parent of all runs."""
    if len(dirs) == 1:
        return [dirs[0].resolve().name or str(dirs[0])]
    res = [d.resolve() for d in dirs]
    common = Path(os.path.commonpath([str(r) for r in res]))
    ids = [str(r.relative_to(common)) for r in res]
    return [i if i != "." else r.name for i, r in zip(ids, res)]


def same_numbers_key(d: Path) -> str | None:
    """What decides a run's numbers: its identity (``run_config/identity.yaml``, written by
    cpg_lab/app/experiment.py) less its ``experiment_name``. Two runs with the same key give the same
    numbers, bit for bit (the same config and seed), whatever sweep ran them. None without the file."""
    f = d / FIRST_HYDRA / IDENTITY
    try:
        ident = OmegaConf.to_container(OmegaConf.load(f)) if f.is_file() else None
    except Exception:
        return None
    if not isinstance(ident, dict):
        return None
    ident.pop("experiment_name", None)
    return json.dumps(ident, sort_keys=True, default=str)


def _drop_copies(read: list, quiet: bool) -> tuple[list, list]:
    """Of the runs read — (folder, info, trials, same_numbers_key, config) — with the same key keep
    one (finished first, then the most trials, then the first found) so that a mean over seeds does
    not count one run twice; the others are returned as skipped (folder, reason)."""
    groups: dict = {}
    for i, (_d, _info, _trials, key, _cfg) in enumerate(read):
        groups.setdefault(i if key is None else key, []).append(i)
    keep, skipped = [], []
    for members in groups.values():
        kept = max(members, key=lambda i: (read[i][1]["finished"], len(read[i][2]), -i))
        keep.append(kept)
        for i in members:
            if i != kept:
                why = f"same config and seed as {read[kept][0]} (the same numbers): not counted twice"
                skipped.append((str(read[i][0]), why))
                if not quiet:
                    print(f"analysis: skipped run folder {read[i][0]}: {why}")
    return [read[i] for i in sorted(keep)], skipped


def load_runs(paths, quiet: bool = False) -> Runs:
    """Read every run folder under ``paths`` (str, Path or a list of them).

    Corrupt runs (missing/unreadable trials.parquet or config) are reported in one line each and
    skipped; unfinished runs (no result.json) are read, flagged ``finished=False`` and listed.
    Raises NoRunsError if there is no run folder at all.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = list(paths)
    for p in paths:
        if not Path(p).exists():
            print(f"analysis: {p}: no such folder")
    dirs = find_run_dirs(paths)
    if not dirs:
        raise NoRunsError(f"no run folders (.hydra/config.yaml) under {', '.join(map(str, paths))}")
    ids = _run_ids(dirs)
    read, skipped = [], []
    for rid, d in zip(ids, dirs):
        try:
            info, trials, cfg = _read_run(d)
        except ValueError as e:
            skipped.append((str(d), str(e)))
            if not quiet:
                print(f"analysis: skipped run folder {d}: {e}")
            continue
        info["run"] = rid
        read.append((d, info, trials, same_numbers_key(d), cfg))
    read, copies = _drop_copies(read, quiet)
    skipped += copies
    infos = [it[1] for it in read]
    trial_parts = [it[2] for it in read]
    configs = {it[1]["run"]: it[4] for it in read}
    results = {it[1]["run"]: it[1]["result"] for it in read}
    if not infos:
        raise NoRunsError("no readable run folders under " + ", ".join(map(str, paths))
                          + f" ({len(skipped)} skipped)")

    ov_keys = sorted({k for i in infos for k in i["overrides"]})
    res_keys = sorted({k for i in infos for k, v in i["result"].items() if np.isscalar(v)})
    rows = []
    for i in infos:
        row = {k: v for k, v in i.items() if k not in ("overrides", "result")}
        for k in ov_keys:
            row[f"override.{k}"] = i["overrides"].get(k)
        for k in res_keys:
            row[f"result.{k}"] = i["result"].get(k)
        rows.append(row)
    runs = pd.DataFrame(rows)
    front = ["run", *KEYS, "finished", "n_trials", "final_reward", "size_m"]
    runs = runs[front + [c for c in runs.columns if c not in front]]

    # trials: concatenate, then attach the keys by run index (categoricals: cheap at 10^6 rows)
    lengths = np.array([len(t) for t in trial_parts])
    run_idx = np.repeat(np.arange(len(trial_parts)), lengths)
    trials = pd.concat(trial_parts, ignore_index=True, sort=False)
    if ROWS_COLUMN in trials.columns:  # reference copies loaded with a run's own trials: 1 trial a row
        trials[ROWS_COLUMN] = trials[ROWS_COLUMN].fillna(1).astype(np.int64)
    key_cols = ["run", *KEYS, "finished"] + [f"override.{k}" for k in ov_keys]
    attach = {}
    for col in key_cols:
        vals = runs[col]
        if col in ("seed",) or vals.dtype == bool:
            attach[col] = vals.to_numpy()[run_idx]
        else:
            cat = pd.Categorical(vals.astype("string").fillna("<none>"))
            attach[col] = pd.Categorical.from_codes(cat.codes[run_idx], cat.categories)
    trials = pd.concat([pd.DataFrame(attach), trials], axis=1)

    out = Runs(runs=runs, trials=trials, skipped=skipped, configs=configs, results=results)
    if not quiet:
        n_unf = int((~runs["finished"]).sum())
        print(f"analysis: {len(runs)} runs, {len(trials)} trials"
              + (f", {len(skipped)} skipped" if skipped else ""))
        if n_unf:
            print(f"analysis: {n_unf} unfinished run(s) (no result.json; excluded from final-reward "
                  f"means): {', '.join(out.unfinished)}")
    return out
