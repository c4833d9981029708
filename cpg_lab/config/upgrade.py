"""A run config saved under an earlier schema, as today's schema has it (docs/architecture.md, "Configs").

What moved or went since, each a key of the saved config (plain data: .hydra/config.yaml, a
checkpoint's identity):
- `task.max_size` is `learner.input.max_size`: the size that turns every unit of the learner's input
  code on (Section 2.2.1) belongs to the code the learner proposes from, not to the task;
- `controller.name` is gone: it named the one controller, the PD law, and nothing read it.
A config already on today's schema comes back unchanged.
"""
from __future__ import annotations

import copy
from typing import Any

MOVED = {"task.max_size": "learner.input.max_size"}
REMOVED = ("controller.name",)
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
    return out
