"""An object as plain data, built from its config (no file per object), on a world-fixed hinge about z.

The hinge resists by two laws, each off at 0 (docs/physics.md, "The objects"): Coulomb friction
`object.hinge_friction` (N·m), which stops the object and holds it below that torque; and viscous
damping `object.hinge_damping` (N·m·s/rad). Each engine carries the law its own way
(cpg_lab/sim/pybullet_engine.py, cpg_lab/sim/mujoco_engine.py); PyBullet's damper is explicit,
ω_{n+1} = (1 − dt·c/I) ω_n, and refused where dt·c/I exceeds `MAX_DAMPING_STEP`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cpg_lab.config.errors import ConfigError

SHAPES = ("sphere", "cylinder", "cube")
# How an object is drawn (cpg_lab/sim/pybullet_engine.py): light, so that the fingers' contact colours stand out
# against it (cpg_lab/sim/picture.py), and its bands dark and white.
OBJECT_RGBA = (0.93, 0.84, 0.62, 1.0)
ANGLE_ZERO_RGBA = (0.12, 0.12, 0.16, 1.0)
QUARTER_TURN_RGBA = (1.0, 1.0, 1.0, 1.0)
# Largest x = dt·c/I the explicit damper may take. Past 1 each step reverses the spin, past 2 it grows;
# at ≤ 0.5 each step keeps at least half the speed and the decay rate −ln(1 − x)/dt is within 39% of c/I.
MAX_DAMPING_STEP = 0.5


def object_radius(obj_cfg) -> float:
    """Half the object's extent across the hinge (a cube's half edge)."""
    return obj_cfg.size / 2 if obj_cfg.shape == "cube" else obj_cfg.size


def object_mass_and_inertia(obj_cfg) -> tuple[float, np.ndarray]:
    """Mass (from density unless given) and principal inertia about the centre, z along the hinge."""
    s, shape = float(obj_cfg.size), obj_cfg.shape
    h = float(obj_cfg.height) if obj_cfg.height is not None else 2 * s
    volume = {"sphere": 4 / 3 * math.pi * s**3, "cylinder": math.pi * s**2 * h, "cube": s**3}[shape]
    m = float(obj_cfg.mass) if obj_cfg.mass is not None else obj_cfg.density * volume
    if shape == "sphere":
        inertia = np.full(3, 0.4 * m * s**2)
    elif shape == "cylinder":
        across = m * (3 * s**2 + h**2) / 12
        inertia = np.array([across, across, 0.5 * m * s**2])
    else:
        inertia = np.full(3, m * s**2 / 6)
    return m, inertia


def validate_object(obj_cfg) -> None:
    if obj_cfg.shape not in SHAPES:
        raise ConfigError(f"object.shape={obj_cfg.shape!r}: use one of {', '.join(SHAPES)}")
    if not obj_cfg.size > 0:
        raise ConfigError(f"object.size={obj_cfg.size}: must be > 0 (a radius, or a cube's edge, in m)")
    for key in ("height", "mass"):
        value = obj_cfg[key]
        if value is not None and not value > 0:
            raise ConfigError(f"object.{key}={value}: must be > 0 (or null for the default)")
    if not obj_cfg.density > 0:
        raise ConfigError(f"object.density={obj_cfg.density}: must be > 0")
    for key in ("friction", "hinge_friction", "hinge_damping"):
        if not obj_cfg[key] >= 0:
            raise ConfigError(f"object.{key}={obj_cfg[key]}: must be ≥ 0")


def physics_step(cfg) -> float:
    """PyBullet's physics step (s) of a composed run config: controller.control_dt /
    physics.pybullet.substeps.<hand>, the step it takes the hand and the object through (and the damper's
    stability depends on)."""
    return cfg.controller.control_dt / int(cfg.physics.pybullet.substeps[str(cfg.hand.name)])


def damping_step(hinge_damping: float, inertia: float, physics_dt: float) -> float:
    """x = dt·c/I: the share of the hinge's speed the explicit damper takes in one physics step."""
    return physics_dt * hinge_damping / inertia


def damped_speed(omega: float, x: float) -> float:
    """One physics step of the explicit damper alone: ω (1 − x)."""
    return omega * (1.0 - x)


def coulomb_speed(omega: float, hinge_friction: float, inertia: float, physics_dt: float) -> float:
    """One physics step of the friction motor alone: |ω| falls by dt·F/I, and stops at 0."""
    drop = physics_dt * hinge_friction / inertia
    return math.copysign(max(abs(omega) - drop, 0.0), omega)


def validate_hinge(obj_cfg, inertia: float, physics_dt: float) -> None:
    """The damper's step within MAX_DAMPING_STEP, else one line with the largest damping this step takes."""
    x = damping_step(float(obj_cfg.hinge_damping), inertia, physics_dt)
    if x > MAX_DAMPING_STEP:
        limit = MAX_DAMPING_STEP * inertia / physics_dt
        raise ConfigError(
            f"object.hinge_damping={obj_cfg.hinge_damping}: dt·c/I = {x:.3g} on {obj_cfg.name} (I = {inertia:.3g} "
            f"kg·m²) at the {physics_dt * 1e3:g} ms physics step (controller.control_dt / physics.pybullet.substeps) exceeds "
            f"{MAX_DAMPING_STEP}: use object.hinge_damping ≤ {limit:.3g}, more physics.pybullet.substeps, or "
            "object.hinge_friction")


@dataclass(frozen=True)
class HingedObject:
    """The object of a config's `object` node on its hinge at `position` (m, world): its shape and size,
    mass and principal inertia (z along the hinge), contact friction and the hinge's two laws."""
    name: str
    shape: str
    size: float  # radius, or a cube's edge (m)
    height: float  # along the hinge (a cylinder's; 2 × size otherwise)
    mass: float
    inertia: np.ndarray  # (3,) principal, about the centre
    friction: float
    hinge_friction: float  # N·m
    hinge_damping: float  # N·m·s/rad
    position: np.ndarray  # (3,)

    @classmethod
    def of(cls, obj_cfg, position) -> "HingedObject":
        validate_object(obj_cfg)
        mass, inertia = object_mass_and_inertia(obj_cfg)
        s = float(obj_cfg.size)
        return cls(str(obj_cfg.name), str(obj_cfg.shape), s, float(obj_cfg.height) if obj_cfg.height is not None else 2 * s,
                   mass, inertia, float(obj_cfg.friction), float(obj_cfg.hinge_friction), float(obj_cfg.hinge_damping),
                   np.asarray(position, dtype=float))

    @property
    def hinge_inertia(self) -> float:
        return float(self.inertia[2])
