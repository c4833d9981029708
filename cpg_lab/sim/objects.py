"""An object built from its config (no file per object), on a world-fixed hinge about z.

The hinge resists by two laws, each off at 0 (docs/physics.md, "The objects"): Coulomb friction
`object.hinge_friction` (N·m), carried by the constraint solver as a velocity motor at target 0 whose
force is capped at that torque, so it stops the object and holds it without overshoot at any step;
and viscous damping `object.hinge_damping` (N·m·s/rad), PyBullet's `jointDamping`, an explicit torque
−c·ω from the step's start: ω_{n+1} = (1 − dt·c/I) ω_n, refused where dt·c/I exceeds
`MAX_DAMPING_STEP`.
"""
from __future__ import annotations

import math

import numpy as np

from cpg_lab.config.errors import ConfigError

SHAPES = ("sphere", "cylinder", "cube")
# How an object is drawn (HingedObject._visual): light, so that the fingers' contact colours stand out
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
    """PyBullet's physics step (s) of a composed run config: controller.control_dt / hand.substeps, the
    step Simulation takes the hand and the object through (and the damper's stability depends on)."""
    return cfg.controller.control_dt / int(cfg.hand.substeps)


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
            f"kg·m²) at the {physics_dt * 1e3:g} ms physics step (controller.control_dt / hand.substeps) exceeds "
            f"{MAX_DAMPING_STEP}: use object.hinge_damping ≤ {limit:.3g}, more hand.substeps, or object.hinge_friction")


class HingedObject:
    """A fixed base at `position` and one link, the object, on a continuous joint about world z,
    stepped every `physics_dt` seconds (the damper's stability depends on it)."""

    def __init__(self, client, obj_cfg, position, physics_dt: float):
        validate_object(obj_cfg)
        mass, inertia = object_mass_and_inertia(obj_cfg)
        validate_hinge(obj_cfg, float(inertia[2]), physics_dt)
        self.cfg, self.client = obj_cfg, client
        s = float(obj_cfg.size)
        h = float(obj_cfg.height) if obj_cfg.height is not None else 2 * s
        if obj_cfg.shape == "sphere":
            shape = dict(shapeType=client.GEOM_SPHERE, radius=s)
        elif obj_cfg.shape == "cylinder":
            shape = dict(shapeType=client.GEOM_CYLINDER, radius=s, height=h)
        else:
            shape = dict(shapeType=client.GEOM_BOX, halfExtents=[s / 2] * 3)
        col = client.createCollisionShape(**shape)
        vis = self._visual(client, shape, s, h)
        self.mass, self.inertia = mass, float(inertia[2])
        self.position = np.asarray(position, dtype=float)
        self.body = client.createMultiBody(
            baseMass=0, basePosition=self.position.tolist(),
            linkMasses=[mass], linkCollisionShapeIndices=[col], linkVisualShapeIndices=[vis],
            linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
            linkParentIndices=[0], linkJointTypes=[client.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1]])
        # The friction motor: target speed 0, at most hinge_friction N·m (0: a free hinge; PyBullet's
        # default motor force would lock it). PyBullet's default damping is replaced by ours.
        client.setJointMotorControl2(self.body, 0, client.VELOCITY_CONTROL, targetVelocity=0.0,
                                     force=float(obj_cfg.hinge_friction))
        client.changeDynamics(self.body, 0, localInertiaDiagonal=inertia.tolist(), linearDamping=0,
                              angularDamping=0, jointDamping=float(obj_cfg.hinge_damping),
                              lateralFriction=float(obj_cfg.friction))

    @staticmethod
    def _visual(client, shape: dict, s: float, h: float) -> int:
        """The shape in sand, crossed by two thin bands through the hinge axis — dark in the plane of its
        angle 0, white a quarter turn on — that stand just proud of its surface, so that a picture from
        any side shows it turning. Visual only: the collision shape is `shape`."""
        def part(kind, radius=0.0, length=0.0, half=(0.0, 0.0, 0.0), turn=(0.0, 0.0, 0.0, 1.0)):
            return dict(shapeType=kind, radius=radius, length=length, halfExtents=list(half), orientation=list(turn))

        kind = shape["shapeType"]
        proud, thin = 1.03, 0.07  # the bands' reach past the surface and their half thickness, × the radius
        if kind == client.GEOM_SPHERE:  # discs on edge: each rim a great circle just outside the sphere
            q = math.sqrt(0.5)
            parts = [part(kind, radius=s)] + [part(client.GEOM_CYLINDER, radius=proud * s, length=2 * thin * s, turn=t)
                                              for t in ((-q, 0, 0, q), (0, q, 0, q))]
        else:  # plates through the axis, as tall as the object
            r, up = (s, h / 2) if kind == client.GEOM_CYLINDER else (s / 2, s / 2)
            main = part(kind, radius=s, length=h) if kind == client.GEOM_CYLINDER else part(kind, half=[s / 2] * 3)
            parts = [main] + [part(client.GEOM_BOX, half=(a * r, b * r, proud * up))
                              for a, b in ((proud, thin), (thin, proud))]
        return client.createVisualShapeArray(
            shapeTypes=[p["shapeType"] for p in parts], radii=[p["radius"] for p in parts],
            lengths=[p["length"] for p in parts], halfExtents=[p["halfExtents"] for p in parts],
            rgbaColors=[OBJECT_RGBA, ANGLE_ZERO_RGBA, QUARTER_TURN_RGBA],
            visualFramePositions=[[0, 0, 0]] * 3, visualFrameOrientations=[p["orientation"] for p in parts])

    def angle(self) -> float:
        """The hinge angle, unwrapped (PyBullet keeps counting past 2π)."""
        return self.client.getJointState(self.body, 0)[0]
