"""A hand: its URDF (scaled as configured), its four controlled DOFs, couplings and held joints."""
from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cpg_lab.config.errors import ConfigError

DOF_SLOTS = ("FE_I", "AA_I", "FE_T", "ROT_T")
PROJECT_ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Dof:
    slot: str
    name: str
    joint: str
    q_min: float  # rad
    q_max: float
    kp: float  # paper's units; the controller scales them
    kd: float


def resolve_dofs(hand_cfg) -> list[Dof]:
    """The four controlled DOFs in slot order; ROT_T follows `hand.thumb.opposition`."""
    opposition = hand_cfg.thumb.opposition
    if opposition not in ("active", "fixed"):
        raise ConfigError(f"hand.thumb.opposition={opposition!r}: use 'active' or 'fixed'")
    specs = dict(hand_cfg.dofs)
    if opposition not in hand_cfg.thumb.rotation_dofs:
        raise ConfigError(f"hand.thumb.rotation_dofs has no '{opposition}' entry: add the DOF ROT_T drives")
    specs["ROT_T"] = hand_cfg.thumb.rotation_dofs[opposition]
    dofs = []
    for slot in DOF_SLOTS:
        if slot not in specs:
            raise ConfigError(f"hand.dofs has no {slot}: every hand declares {', '.join(DOF_SLOTS[:3])}")
        s = specs[slot]
        lo, hi = s.range_deg
        key = f"hand.dofs.{slot}.range_deg" if slot != "ROT_T" else f"hand.thumb.rotation_dofs.{opposition}.range_deg"
        if not lo < hi:
            raise ConfigError(f"{key}={list(s.range_deg)}: min must be below max")
        if s.kp <= 0 or s.kd < 0:
            raise ConfigError(f"{key.rsplit('.', 1)[0]}: kp must be > 0 and kd ≥ 0 (got {s.kp}, {s.kd})")
        dofs.append(Dof(slot, s.name, s.joint, math.radians(lo), math.radians(hi), float(s.kp), float(s.kd)))
    unknown = set(hand_cfg.dofs) - set(DOF_SLOTS[:3])
    if unknown:
        raise ConfigError(f"hand.dofs has {sorted(unknown)}: the slots are {', '.join(DOF_SLOTS[:3])} (ROT_T comes from hand.thumb)")
    return dofs


def urdf_path(hand_cfg) -> Path:
    path = Path(hand_cfg.urdf)
    return path if path.is_absolute() else PROJECT_ROOT / path


def _scale_vec(text: str, s: float) -> str:
    return " ".join(f"{float(v) * s:.9g}" for v in text.split())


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


class Hand:
    """Loads the hand into a client and knows its joint indices. Holds no simulation state."""

    def __init__(self, client, hand_cfg):
        self.cfg = hand_cfg
        if not hand_cfg.scale > 0:
            raise ConfigError(f"hand.scale={hand_cfg.scale}: must be > 0")
        self.dofs = resolve_dofs(hand_cfg)
        tree = scaled_urdf(urdf_path(hand_cfg), float(hand_cfg.scale), bool(hand_cfg.scale_mass))
        self.urdf_joints = {j.get("name"): j.get("type") for j in tree.iter("joint")}
        self._check_joints()
        with tempfile.TemporaryDirectory() as tmp:
            file = os.path.join(tmp, "hand.urdf")
            tree.write(file)
            self.body = client.loadURDF(file, useFixedBase=True, flags=client.URDF_USE_INERTIA_FROM_FILE)
        self.client = client
        info = [client.getJointInfo(self.body, i) for i in range(client.getNumJoints(self.body))]
        self.joint_index = {i[1].decode(): i[0] for i in info}
        self.link_index = {i[12].decode(): i[0] for i in info}
        self.movable = [i[0] for i in info if i[2] != client.JOINT_FIXED]
        self.dof_joints = [self.joint_index[d.joint] for d in self.dofs]
        self.q_min = np.array([d.q_min for d in self.dofs])
        self.q_max = np.array([d.q_max for d in self.dofs])
        start = {self.joint_index[j]: math.radians(a) for j, a in hand_cfg.start_deg.items()}
        if hand_cfg.thumb.opposition == "fixed":
            start[self.joint_index[hand_cfg.thumb.rotation_dofs.active.joint]] = math.radians(
                hand_cfg.thumb.fixed_opposition_deg)
        self.start = {j: start.get(j, 0.0) for j in self.movable}
        self.couplings = [(self.joint_index[c.joint], self.joint_index[c.master], float(c.ratio))
                          for c in hand_cfg.couplings]
        slaves = {c[0] for c in self.couplings}
        self.held = [j for j in self.movable if j not in self.dof_joints and j not in slaves]
        for key, link in [(f"hand.finger_links.{f}", link) for f, ls in hand_cfg.finger_links.items() for link in ls] + \
                [(f"hand.tips.{f}", link) for f, link in hand_cfg.tips.items()]:
            if link not in self.link_index:
                raise ConfigError(f"{key}: link {link!r} is not in {hand_cfg.urdf}")
        for finger in ("index", "thumb"):
            if finger not in hand_cfg.tips:
                raise ConfigError(f"hand.tips has no {finger!r}: name its fingertip link")
        self.finger_of_link = {self.link_index[link]: finger
                               for finger, links in hand_cfg.finger_links.items() for link in links}
        self.tip_links = [self.link_index[hand_cfg.tips[f]] for f in ("index", "thumb")]

    def _check_joints(self) -> None:
        cfg = self.cfg
        named = [(f"hand.dofs.{d.slot}.joint" if d.slot != "ROT_T" else f"hand.thumb.rotation_dofs.{cfg.thumb.opposition}.joint", d.joint)
                 for d in self.dofs]
        named += [(f"hand.couplings[{i}]", c.joint) for i, c in enumerate(cfg.couplings)]
        named += [(f"hand.couplings[{i}].master", c.master) for i, c in enumerate(cfg.couplings)]
        named += [(f"hand.start_deg.{j}", j) for j in cfg.start_deg]
        named += [("hand.thumb.rotation_dofs.active.joint", cfg.thumb.rotation_dofs["active"].joint)] \
            if "active" in cfg.thumb.rotation_dofs else []
        for key, joint in named:
            kind = self.urdf_joints.get(joint)
            if kind is None:
                raise ConfigError(f"{key}: joint {joint!r} is not in {cfg.urdf} (its joints: "
                                  f"{', '.join(j for j, t in self.urdf_joints.items() if t != 'fixed')})")
            if kind == "fixed":
                raise ConfigError(f"{key}: joint {joint!r} is fixed in {cfg.urdf}: name a movable joint")

    def out_to_q_des(self, out: np.ndarray) -> np.ndarray:
        """q_des = q_min + out · (q_max − q_min) per DOF (SPEC §2)."""
        return self.q_min + np.asarray(out) * (self.q_max - self.q_min)
