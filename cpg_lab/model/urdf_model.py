"""The hand model PyBullet loads, written per config from a committed URDF: every length scaled
(`hand.scale`), held joints frozen into fixed joints (`hand.held_as: fixed`), and each finger link's
cylinder + end sphere merged into one capsule (`hand.collision_shape: capsule`). docs/physics.md says
why each is the same model, and what each costs."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from cpg_lab import exact
from cpg_lab.config.errors import ConfigError


def _scale_vec(text: str, s: float) -> str:
    return " ".join(f"{float(v) * s:.9g}" for v in text.split())


def _vec(element, attr: str, default: str = "0 0 0") -> np.ndarray:
    return np.array([float(v) for v in (element.get(attr) if element is not None and element.get(attr)
                                        else default).split()])


def scaled_urdf(path: Path, scale: float, scale_mass: bool) -> ET.ElementTree:
    """The URDF with every length × scale (and mass × s³, inertia × s⁵ if scale_mass)."""
    if not path.is_file():
        raise ConfigError(f"hand.urdf: no file at {path}: fix the path (relative to the project root)")
    try:
        tree = ET.parse(path)
    except ET.ParseError as err:
        raise ConfigError(f"hand.urdf: {path} is not valid XML ({err}): regenerate it with urdf/generate.py") from None
    if tree.getroot().tag != "robot":
        raise ConfigError(f"hand.urdf: {path} has no <robot> root: not a URDF")
    if scale == 1.0:
        return tree
    for origin in tree.iter("origin"):
        if "xyz" in origin.attrib:
            origin.set("xyz", _scale_vec(origin.get("xyz"), scale))
    for tag, attrs in (("cylinder", ("radius", "length")), ("sphere", ("radius",)), ("box", ("size",))):
        for geom in tree.iter(tag):
            for a in attrs:
                geom.set(a, _scale_vec(geom.get(a), scale))
    if scale_mass:
        for mass in tree.iter("mass"):
            mass.set("value", _scale_vec(mass.get("value"), scale**3))
        for inertia in tree.iter("inertia"):
            for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                inertia.set(a, _scale_vec(inertia.get(a), scale**5))
    return tree


def rpy_matrix(rpy) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw as a rotation matrix: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def matrix_rpy(m: np.ndarray) -> tuple[float, float, float]:
    """The inverse of rpy_matrix; at pitch ±90° (gimbal lock) roll is taken as 0."""
    sp = -m[2, 0]
    if abs(sp) < 1 - 1e-12:
        return math.atan2(m[2, 1], m[2, 2]), math.asin(sp), math.atan2(m[1, 0], m[0, 0])
    return 0.0, math.copysign(math.pi / 2, sp), math.atan2(-m[0, 1], m[1, 1])


def axis_rotation(axis, angle: float) -> np.ndarray:
    """Rotation by `angle` about the unit vector `axis` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * exact.matmul(kx, kx)


def freeze_joints(tree: ET.ElementTree, angles: dict[str, float]) -> None:
    """Turn each named joint into a fixed joint at `angle` (rad): the child frame a URDF joint puts at
    origin · Rot(axis, q) becomes the fixed origin itself, so the link sits exactly where the held joint
    held it, and PyBullet has one degree of freedom fewer to step."""
    joints = {j.get("name"): j for j in tree.iter("joint")}
    for name, angle in angles.items():
        joint = joints[name]
        if joint.get("type") not in ("revolute", "continuous"):
            raise ConfigError(f"joint {name!r} is {joint.get('type')}: only a revolute joint can be held")
        origin = joint.find("origin")
        if origin is None:
            origin = ET.SubElement(joint, "origin")
        if angle != 0.0:
            rot = exact.matmul(rpy_matrix(_vec(origin, "rpy")), axis_rotation(_vec(joint.find("axis"), "xyz", "1 0 0"), angle))
            origin.set("rpy", " ".join(f"{v:.12g}" for v in matrix_rpy(rot)))
        joint.set("type", "fixed")
        for tag in ("axis", "limit", "dynamics"):
            for child in joint.findall(tag):
                joint.remove(child)


def capsule_shapes(tree: ET.ElementTree) -> int:
    """Merge each link's collision cylinder and the sphere of the same radius at one of its ends into a
    capsule (PyBullet's `<capsule>`: a cylinder of that length with a hemisphere at each end). The far
    hemisphere is the sphere; the near one lies inside the parent link's end sphere (or the knuckle),
    so the finger's surface is unchanged. Returns how many links were merged."""
    merged = 0
    for link in tree.iter("link"):
        cols = link.findall("collision")
        cyls = [c for c in cols if c.find("geometry/cylinder") is not None]
        spheres = [c for c in cols if c.find("geometry/sphere") is not None]
        if len(cyls) != 1 or len(spheres) != 1:
            continue
        cyl_el, sph_el = cyls[0], spheres[0]
        cyl, sph = cyl_el.find("geometry/cylinder"), sph_el.find("geometry/sphere")
        radius, length = float(cyl.get("radius")), float(cyl.get("length"))
        if not math.isclose(float(sph.get("radius")), radius, rel_tol=1e-9):
            continue
        centre = _vec(cyl_el.find("origin"), "xyz")
        axis = rpy_matrix(_vec(cyl_el.find("origin"), "rpy"))[:, 2]  # a URDF cylinder lies along its z
        offset = _vec(sph_el.find("origin"), "xyz") - centre
        if not math.isclose(abs(float(offset @ axis)), length / 2, rel_tol=1e-6, abs_tol=1e-9) or \
                np.linalg.norm(np.cross(offset, axis)) > 1e-4 * length:
            continue
        geometry = cyl_el.find("geometry")
        geometry.remove(cyl)
        ET.SubElement(geometry, "capsule", radius=cyl.get("radius"), length=cyl.get("length"))
        link.remove(sph_el)
        merged += 1
    return merged
