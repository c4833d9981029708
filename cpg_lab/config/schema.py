"""Structured-config schemas: typed defaults registered in Hydra's ConfigStore.

conf/config.yaml starts from `run_schema`, which types the hand, object, controller and task nodes, so a
wrong type or an unknown key in any of their files or overrides fails when the config is composed.
Value checks that types cannot express (a size ≤ 0, a range with min ≥ max) live with the component
that uses the value, raised as ConfigError before any trial runs.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf


@dataclass
class DofConfig:
    name: str = MISSING  # the paper's name of the DOF on this hand (FE_I, AA_I, FE_T, O_T, AA_T)
    joint: str = MISSING  # the URDF joint it drives
    range_deg: list[float] = field(default_factory=lambda: [0.0, 90.0])
    kp: float = MISSING  # the paper's gain; multiplied by controller.gain_scale
    kd: float = MISSING


@dataclass
class CouplingConfig:
    joint: str = MISSING  # the slave joint
    master: str = MISSING
    ratio: float = 1.0  # slave angle = ratio · master angle


@dataclass
class ThumbConfig:
    opposition: str = "active"  # active: ROT_T drives the opposition joint; fixed: opposition held
    fixed_opposition_deg: float = 0.0  # where a fixed opposition is held
    rotation_dofs: dict[str, DofConfig] = field(default_factory=dict)  # keys: active, fixed


@dataclass
class HandConfig:
    name: str = MISSING
    urdf: str = MISSING  # relative to the project root, or absolute
    scale: float = 1.0  # uniform geometric scale of the hand (lengths, radii, joint origins)
    scale_mass: bool = True  # with scale ≠ 1: mass × scale³, inertia × scale⁵ (same density)
    dofs: dict[str, DofConfig] = field(default_factory=dict)  # slots FE_I, AA_I, FE_T
    thumb: ThumbConfig = field(default_factory=ThumbConfig)
    couplings: list[CouplingConfig] = field(default_factory=list)
    start_deg: dict[str, float] = field(default_factory=dict)  # joint → angle; unlisted joints at 0
    finger_links: dict[str, list[str]] = field(default_factory=dict)  # index/thumb → links that count as that finger
    tips: dict[str, str] = field(default_factory=dict)  # index/thumb → fingertip frame link
    friction: float = 1.0
    object_anchor: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # hand frame, scales with the hand
    object_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # × object radius, added to the anchor
    substeps: int = 6  # physics sub-steps per 10 ms control step (stability depends on the hand)
    # How the model PyBullet loads is simplified (docs/physics.md, "the faster physics"); the defaults
    # here are the unsimplified model, conf/hand/*.yaml choose.
    held_as: str = "motor"  # held joints: fixed (frozen into the model) | motor (position motors)
    collision_shape: str = "cylinder_sphere"  # finger links: capsule | cylinder_sphere (as the URDF has them)
    unreachable_links: list[str] = field(default_factory=list)  # links never tested against the object


@dataclass
class ObjectConfig:
    name: str = MISSING
    shape: str = MISSING  # sphere | cylinder | cube
    size: float = MISSING  # radius (cube: edge), m
    height: Optional[float] = None  # cylinder height along the hinge; None: 2 × radius
    mass: Optional[float] = None  # kg; None: from density
    density: float = 500.0  # kg/m³ (not in the paper)
    friction: float = 1.0
    hinge_friction: float = 0.0  # N·m, Coulomb: the hinge's velocity motor at target 0 with this force; 0 free
    hinge_damping: float = 0.0  # N·m·s/rad, viscous (explicit; dt·c/I ≤ 0.5, docs/physics.md); 0 free


@dataclass
class ControllerConfig:
    name: str = "pd"
    control_dt: float = 0.01  # s, one step of the CPG trajectory (the paper's integration step)
    gain_scale: float = 1e-3  # the paper's Kp, Kd read as N·mm/rad (SPEC §3)
    armature_factor: float = 100.0  # link inertia × this: a reflected motor inertia (SPEC §3)
    gravity_compensation: bool = True
    gravity: list[float] = field(default_factory=lambda: [0.0, 0.0, -9.81])
    max_joint_velocity: float = 90.0  # rad/s; above it the physics is called diverged (Bullet clamps at 100)
    max_range_excursion_deg: float = 10.0  # a DOF this far past its range: diverged too
    solver_iterations: int = 50


@dataclass
class TaskConfig:
    direction: int = 0  # 0: |net rotation|; +1 / −1: signed, that way counts
    reward_unit: str = "rad"  # rad | turn (rotation / 2π) | rad_per_s (rotation / trial duration): docs/cpg_and_learner.md
    reward_scale: float = 1.0  # a fixed constant on top of the unit
    steps: int = 300  # control steps per trial
    max_size: float = 0.036  # m: the size that turns all eight units of the input's size code on


@dataclass
class CurriculumConfig:
    """Learning across objects: one network trained on several (issue 7, part 3). Empty: cfg.object only."""
    objects: dict[str, ObjectConfig] = field(default_factory=dict)  # name → object; trials draw uniformly
    held_out: Optional[str] = None  # one of `objects`, never trained on, evaluated with the rest


@dataclass
class RunConfig:
    """The top-level keys of conf/config.yaml."""
    hand: HandConfig = field(default_factory=HandConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    cpg: Any = MISSING
    learner: Any = MISSING
    paths: Any = MISSING
    experiment_name: str = "default"
    seed: int = 0
    trials: int = 5000
    checkpoint_every: int = 250
    rollout_trials: list[int] = field(default_factory=lambda: [0, -1])  # noise-free rollouts at these trials (−1: the last)
    eval_every: int = 0  # also a noise-free evaluation reward every N trials (0: only at the rollouts)
    final_fraction: float = 0.05  # "reward at the end of learning": mean over this last fraction
    overwrite: bool = False  # re-run a finished run in place (otherwise it is skipped)
    progress: str = "auto"  # auto | bar | log | none
    log_every: int = 100


def run_id(override_dirname: str) -> str:
    """A run folder's name: its overrides ('defaults' for none), '/' kept out of it."""
    return override_dirname.replace("/", "_") or "defaults"


def register_configs() -> None:
    """The top-level schema types every group node, so the group files need no schema of their own;
    and the resolvers conf/ uses (`${cwd:}`, `${run_id:...}`)."""
    ConfigStore.instance().store(name="run_schema", node=RunConfig)
    if not OmegaConf.has_resolver("run_id"):
        OmegaConf.register_new_resolver("run_id", run_id)
        OmegaConf.register_new_resolver("cwd", os.getcwd)


def with_defaults(cfg) -> Any:
    """A saved run config (`.hydra/config.yaml`) on today's schema: keys added since take their
    defaults, so an older run can still be rebuilt (e.g. to render it)."""
    return OmegaConf.merge(OmegaConf.structured(RunConfig), cfg)
