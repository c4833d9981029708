"""Rewrite committed run folders of an earlier schema on today's, once, so that no reader of an older
schema is needed (docs/architecture.md, "Configs").

    python scripts/migrate_runs.py results          # rewrites in place
    python scripts/migrate_runs.py --check results  # exit 1 if a folder needs it

What an earlier schema wrote differently, and its place today:
- the config (`.hydra/config.yaml`, `run_config/config.yaml`) and the kept identity
  (`run_config/identity.yaml`): `task.max_size` is `learner.input.max_size`; `controller.name` (the one
  controller) goes; PyBullet's `hand.substeps` is `physics.pybullet.substeps.<hand>` and
  `controller.solver_iterations` `physics.pybullet.solver_iterations`; MuJoCo's `physics.<key>` is
  `physics.mujoco.<key>`; a config without `task.reward_unit` counted in rad, the one unit then;
- `trials.parquet`'s per-trial `object` column is `trial_object`.
Nothing else changes: every value stays, a folder already on today's schema is left byte for byte, and
each file is replaced whole (written beside, then renamed), so an interrupted migration can be run again.
"""
from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path
from typing import Any

import pandas as pd
import yaml
from omegaconf import OmegaConf
from omegaconf._utils import get_yaml_loader  # the YAML dialect OmegaConf writes and reads

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis.downsample import write_small_parquet  # noqa: E402
from analysis.loading import find_run_dirs  # noqa: E402
from cpg_lab import records  # noqa: E402

MOVED = {"task.max_size": "learner.input.max_size"}
REMOVED = ("controller.name",)
MUJOCO_KEYS = ("timestep", "integrator", "solver", "iterations", "ls_iterations", "tolerance", "cone", "impratio",
               "solref", "solimp", "equality_solref", "equality_solimp", "limit_solref", "hinge_friction_solref",
               "hinge_friction_solimp")   # physics.<key> before the engines' settings had their own nodes
EARLIER_TRIAL_COLUMNS = {"object": records.TRIAL_OBJECT}
CONFIGS = (f"{records.HYDRA}/config.yaml", f"{records.FIRST_HYDRA}/config.yaml")
IDENTITY = f"{records.FIRST_HYDRA}/{records.IDENTITY}"
_ABSENT = object()


def _pop(tree: dict, key: str) -> Any:
    *parents, last = key.split(".")
    for part in parents:
        tree = tree.get(part) if isinstance(tree, dict) else None
    return tree.pop(last, _ABSENT) if isinstance(tree, dict) else _ABSENT


def _put(tree: dict, key: str, value: Any) -> None:
    """Set `key` unless it is set already (or a part of its path is not a mapping)."""
    *parents, last = key.split(".")
    for part in parents:
        tree = tree.setdefault(part, {})
        if not isinstance(tree, dict):
            return
    tree.setdefault(last, value)


def todays(saved: dict) -> dict:
    """A saved config (plain containers) with every key at its place today; today's comes back equal."""
    out = copy.deepcopy(saved)
    for old, new in MOVED.items():
        value = _pop(out, old)
        if value is not _ABSENT:
            _put(out, new, value)
    for key in REMOVED:
        _pop(out, key)
    if isinstance(out.get("task"), dict):
        out["task"].setdefault("reward_unit", "rad")
    substeps, iterations = _pop(out, "hand.substeps"), _pop(out, "controller.solver_iterations")
    physics = out.get("physics") if isinstance(out.get("physics"), dict) else None
    if ((physics or {}).get("engine") or "pybullet") == "pybullet":
        hand = (out.get("hand") or {}).get("name") if isinstance(out.get("hand"), dict) else None
        if substeps is not _ABSENT and hand is not None:
            _put(out, f"physics.pybullet.substeps.{hand}", substeps)
        if iterations is not _ABSENT:
            _put(out, "physics.pybullet.solver_iterations", iterations)
    if physics is not None:
        moved = {k: physics.pop(k) for k in MUJOCO_KEYS if k in physics}
        moved = {k: v for k, v in moved.items() if v is not None}   # null: "not this engine's"
        if moved:
            _put(out, "physics.mujoco", {})
            for k, v in moved.items():
                out["physics"]["mujoco"].setdefault(k, v)
    return out


def _yaml_of(path: Path, sort_keys: bool) -> str | None:
    """The file's config on today's schema as OmegaConf writes it, or None where it is already."""
    text = path.read_text()
    saved = yaml.load(text, Loader=get_yaml_loader())
    now = todays(saved)
    return None if now == saved else OmegaConf.to_yaml(OmegaConf.create(now), sort_keys=sort_keys)


def migrate_run(run_dir: Path, write: bool = True) -> list[str]:
    """The files of one run folder that are not on today's schema (rewritten unless `write` is False)."""
    changed = []
    for name, sort_keys in [*((c, False) for c in CONFIGS), (IDENTITY, True)]:
        path = run_dir / name
        text = _yaml_of(path, sort_keys) if path.is_file() else None
        if text is not None:
            changed.append(name)
            if write:
                records.atomic_write_bytes(path, text.encode())
    trials = run_dir / records.TRIALS
    if trials.is_file():
        frame = pd.read_parquet(trials)
        renamed = {o: n for o, n in EARLIER_TRIAL_COLUMNS.items() if o in frame.columns and n not in frame.columns}
        if renamed:
            changed.append(records.TRIALS)
            if write:
                tmp = trials.with_name(f".{trials.name}.migrating")
                write_small_parquet(frame.rename(columns=renamed), tmp)
                tmp.replace(trials)
    return changed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--check", action="store_true", help="change nothing; exit 1 if a folder needs migrating")
    a = ap.parse_args(argv)
    missing = [str(f) for f in a.folders if not f.is_dir()]
    if missing:
        print(f"migrate_runs: no such folder: {', '.join(missing)}", file=sys.stderr)
        return 2
    runs = find_run_dirs(a.folders)
    needs = {d: files for d in runs if (files := migrate_run(d, write=not a.check))}
    files = sum(len(f) for f in needs.values())
    verb = "need" if a.check else "rewritten:"
    print(f"migrate_runs: {len(runs)} run folder(s); {len(needs)} {verb} {files} file(s)")
    return 1 if a.check and needs else 0


if __name__ == "__main__":
    raise SystemExit(main())
