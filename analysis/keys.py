"""What the analysis groups runs by and in which order: the paper's sizes, shapes, CPGs and hands, and the
split keys — the settings whose levels are never averaged together (docs/analysis.md, "Grouping keys").
Plain names and orderings over frames; loading.py fills the columns, every table and figure reads them."""

from __future__ import annotations

import pandas as pd

from cpg_lab.names import CPG_ORDER, cpg_key  # noqa: F401 - the analysis's names for them
from cpg_lab.config.schema import CpgConfig, HandConfig, ObjectConfig, PhysicsConfig, TaskConfig, ThumbConfig

SIZES = ("small", "medium", "large")
SHAPES = ("sphere", "cylinder", "cube")
SIZE_M = {"small": 0.028, "medium": 0.032, "large": 0.036}   # radius or cube edge (paper §3)
KEYS = ("hand", "object", "shape", "size", "cpg", "learner", "seed")
# Besides hand × object × CPG, what the final-reward table and the reward curves keep apart: runs of
# another learner, hand size, thumb mode, hinge damping, initial phase or object friction (the
# ablations of docs/reproduction.md), another physics engine, hinge friction or reward unit (the
# calibrated hinge against the free one, PyBullet against MuJoCo) are never averaged together. The one
# place to add a key (with its default, the schema's, in SPLIT_DEFAULTS and its column in loading._read_run);
# ``split_groups`` orders the levels (the default first), ``split_label`` names them.
SPLIT_KEYS = ("learner", "engine", "hinge_friction", "reward_unit", "hand_scale", "opposition", "hinge_damping",
              "initial_phase", "friction")
SPLIT_DEFAULTS = {"engine": PhysicsConfig.engine, "hinge_friction": ObjectConfig.hinge_friction,
                  "reward_unit": TaskConfig.reward_unit, "hand_scale": HandConfig.scale,
                  "opposition": ThumbConfig.opposition, "hinge_damping": ObjectConfig.hinge_damping,
                  "initial_phase": CpgConfig.initial_phase, "friction": ObjectConfig.friction}
LEARNER_ORDER = ("actor_critic", "cma_es", "random_search")
CURRICULUM_OBJECT = "curriculum"   # the ``object`` key of a run trained across objects (+ ``held_out``)
FIRST_HAND = "icub"   # the paper's first hand: tables and figures list it first


def hand_order(hand) -> tuple:
    """Sort key of a hand: the iCub first, then the others by name."""
    return (str(hand).lower() != FIRST_HAND, str(hand))


def size_label(size) -> str:
    """'small'/'medium'/'large' from a label or a length in metres (radius / edge)."""
    if size is None:
        return "unknown"
    if isinstance(size, str):
        try:
            size = float(size)
        except ValueError:
            return size
    for lab, m in SIZE_M.items():
        if abs(float(size) - m) < 5e-4:
            return lab
    return f"{float(size):g}"


def object_dimension_m(obj_cfg: dict | None, size=None) -> float:
    """Radius (sphere, cylinder) or edge (cube) in metres: the object's ``size`` (ObjectConfig)."""
    v = (obj_cfg or {}).get("size", size)
    if isinstance(v, (int, float)):
        return float(v)
    return SIZE_M.get(str(v), float("nan"))


def cpg_sort_key(name) -> tuple:
    k = cpg_key(name)
    return (CPG_ORDER.index(k) if k in CPG_ORDER else len(CPG_ORDER), str(name))


def _level_key(key: str, v):
    if key == "learner":
        return (LEARNER_ORDER.index(v) if v in LEARNER_ORDER else len(LEARNER_ORDER), 0, str(v))
    first = 0 if key in SPLIT_DEFAULTS and v == SPLIT_DEFAULTS[key] else 1
    try:
        f = float(v)
        return (first, 0, f) if f == f else (first, 2, 0.0)
    except (TypeError, ValueError):
        return (first, 1, str(v))


def varying_split_keys(df: pd.DataFrame) -> list[str]:
    """The SPLIT_KEYS that take more than one value in ``df`` (e.g. one hand's rows)."""
    return [k for k in SPLIT_KEYS if k in df.columns and df[k].nunique(dropna=False) > 1]


def split_groups(df: pd.DataFrame, keys=SPLIT_KEYS):
    """[(levels {key: value}, rows)] of ``df`` per combination of ``keys`` (default SPLIT_KEYS), in a
    fixed order (actor_critic first; each key's default level first — SPLIT_DEFAULTS — then the others,
    numbers ascending)."""
    keys = [k for k in keys if k in df.columns]
    if not keys or df.empty:
        return [({}, df)]
    groups = [(dict(zip(keys, v if isinstance(v, tuple) else (v,))), g)
              for v, g in df.groupby(keys, sort=False, dropna=False)]
    return sorted(groups, key=lambda kg: [_level_key(k, kg[0][k]) for k in keys])


def rows_at(df: pd.DataFrame | None, levels: dict) -> pd.DataFrame | None:
    """The rows of ``df`` whose columns equal ``levels`` ({column: value}; NaN matches NaN; a column
    ``df`` lacks is not asked). None or an empty frame comes back as it is."""
    if df is None or df.empty:
        return df
    keep = pd.Series(True, index=df.index)
    for k, v in levels.items():
        if k in df:
            keep &= df[k].eq(v) | (df[k].isna() & pd.isna(v))
    return df[keep]


# a key's name in labels (the key itself if not here)
SPLIT_NAMES = {"learner": "", "engine": "", "hinge_friction": "hinge friction", "reward_unit": "reward in",
               "hand_scale": "scale", "hinge_damping": "hinge damping", "initial_phase": "phases start"}


def split_label(levels: dict, keys=SPLIT_KEYS) -> str:
    """'cma_es', 'scale 1.62', 'opposition fixed', joined by ', ' — only for ``keys``."""
    out = []
    for k in keys:
        if k not in levels:
            continue
        v = levels[k]
        value = f"{v:g}" if isinstance(v, (int, float)) else str(v)
        name = SPLIT_NAMES.get(k, k)
        out.append(f"{name} {value}" if name else value)
    return ", ".join(out)
