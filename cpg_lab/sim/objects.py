"""An object built from its config (no file per object), on a world-fixed hinge about z, free in it."""
from __future__ import annotations

import math

import numpy as np

from cpg_lab.config.errors import ConfigError

SHAPES = ("sphere", "cylinder", "cube")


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
    if obj_cfg.friction < 0 or obj_cfg.hinge_damping < 0:
        raise ConfigError("object.friction and object.hinge_damping must be ≥ 0")


class HingedObject:
    """A fixed base at `position` and one link, the object, on a continuous joint about world z."""

    def __init__(self, client, obj_cfg, position):
        validate_object(obj_cfg)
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
        mass, inertia = object_mass_and_inertia(obj_cfg)
        self.mass = mass
        self.position = np.asarray(position, dtype=float)
        self.body = client.createMultiBody(
            baseMass=0, basePosition=self.position.tolist(),
            linkMasses=[mass], linkCollisionShapeIndices=[col], linkVisualShapeIndices=[vis],
            linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
            linkParentIndices=[0], linkJointTypes=[client.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1]])
        # PyBullet's default velocity motor would lock the hinge, its default damping slow it.
        client.setJointMotorControl2(self.body, 0, client.VELOCITY_CONTROL, force=0)
        client.changeDynamics(self.body, 0, localInertiaDiagonal=inertia.tolist(), linearDamping=0,
                              angularDamping=0, jointDamping=float(obj_cfg.hinge_damping),
                              lateralFriction=float(obj_cfg.friction))

    @staticmethod
    def _visual(client, shape: dict, s: float, h: float) -> int:
        """The shape in orange, with a dark stripe on its top so that a picture shows it turning."""
        kind = shape["shapeType"]
        extent = {client.GEOM_BOX: s / 2, client.GEOM_CYLINDER: s}.get(kind, 0.55 * s)
        top = {client.GEOM_BOX: s / 2, client.GEOM_CYLINDER: h / 2}.get(kind, 0.82 * s)
        main = dict(shapeType=kind, rgbaColor=[0.9, 0.5, 0.1, 1.0])
        main.update({"radius": s} if kind != client.GEOM_BOX else {"halfExtents": [s / 2] * 3})
        if kind == client.GEOM_CYLINDER:
            main["length"] = h
        stripe = dict(shapeType=client.GEOM_BOX, halfExtents=[extent * 0.9, extent * 0.12, extent * 0.1],
                      rgbaColor=[0.15, 0.15, 0.3, 1.0])
        return client.createVisualShapeArray(
            shapeTypes=[main["shapeType"], stripe["shapeType"]],
            radii=[main.get("radius", 0.0), 0.0], lengths=[main.get("length", 0.0), 0.0],
            halfExtents=[main.get("halfExtents", [0, 0, 0]), stripe["halfExtents"]],
            rgbaColors=[main["rgbaColor"], stripe["rgbaColor"]],
            visualFramePositions=[[0, 0, 0], [0, 0, top]])

    def angle(self) -> float:
        """The hinge angle, unwrapped (PyBullet keeps counting past 2π)."""
        return self.client.getJointState(self.body, 0)[0]
