"""A run config saved under an earlier schema, as today's schema has it (docs/architecture.md, "Configs").

What moved or went since, each a key of the saved config (plain data: .hydra/config.yaml, a
checkpoint's identity):
- `task.max_size` is `learner.input.max_size`: the size that turns every unit of the learner's input
  code on (Section 2.2.1) belongs to the code the learner proposes from, not to the task;
- `controller.name` is gone: it named the one controller, the PD law, and nothing read it;
- each engine's own settings are under its name: PyBullet's `hand.substeps` is
  `physics.pybullet.substeps.<hand>` and `controller.solver_iterations` is
  `physics.pybullet.solver_iterations` (under MuJoCo they were 0, "not used", and go); MuJoCo's
  `physics.<key>` is `physics.mujoco.<key>`;
- `task.reward_unit` was not there: a run saved without it counted its reward in rad, the one unit
  then, whatever today's default is.
A config already on today's schema comes back unchanged.
"""
from __future__ import annotations

import copy
from typing import Any

MOVED = {"task.max_size": "learner.input.max_size"}
REMOVED = ("controller.name",)
MUJOCO_KEYS = ("timestep", "integrator", "solver", "iterations", "ls_iterations", "tolerance", "cone", "impratio",
               "solref", "solimp", "equality_solref", "equality_solimp", "limit_solref", "hinge_friction_solref",
               "hinge_friction_solimp")   # physics.<key> before the engines' settings had their own nodes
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


def upgraded(saved: dict) -> dict:
    """`saved` (plain containers) with every moved key at its place today and every removed one gone."""
    out = copy.deepcopy(saved)
    for old, new in MOVED.items():
        value = _pop(out, old)
        if value is not _ABSENT:
            _put(out, new, value)
    for key in REMOVED:
        _pop(out, key)
    if isinstance(out.get("task"), dict):
        out["task"].setdefault("reward_unit", "rad")
    _engine_settings(out)
    return out


def _engine_settings(out: dict) -> None:
    """The engines' own settings moved under physics.pybullet / physics.mujoco (see above)."""
    substeps, iterations = _pop(out, "hand.substeps"), _pop(out, "controller.solver_iterations")
    physics = out.get("physics") if isinstance(out.get("physics"), dict) else None
    engine = (physics or {}).get("engine") or "pybullet"
    if engine == "pybullet":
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
