"""A hand as plain data, read from its config and URDF alone (no engine): the model an engine loads
(cpg_lab/model/urdf_model.py), its four controlled DOFs, couplings, held joints, start pose and the
links that count as each finger. Joints and links are named as in the URDF; each engine finds its own
indices for them."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cpg_lab.config.errors import ConfigError
from cpg_lab.records import DOF_SLOTS, FINGERS
from cpg_lab.model.urdf_model import capsule_shapes, freeze_joints, scaled_urdf

HELD_AS = ("fixed", "motor")  # a held joint: frozen into a fixed joint of the model, or held by a position motor
COLLISION_SHAPES = ("capsule", "cylinder_sphere")
PROJECT_ROOT = Path(__file__).resolve().parents[2]

__all__ = ["DOF_SLOTS", "Dof", "Hand", "resolve_dofs", "urdf_path"]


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


class Hand:
    """The hand of a composed config's `hand` node, checked (one ConfigError line naming the key).

    `model` is the URDF as every engine loads it (scaled, held joints frozen, capsules, as `hand.*`
    chooses); `movable` its joints that move, in the file's order; `start` their start angles (rad);
    `couplings` (follower, driver, ratio); `held` the movable joints neither driven nor coupled (held
    by motors, `hand.held_as: motor`); `armature_links` the links whose inertia the armature scales."""

    def __init__(self, hand_cfg):
        self.cfg = hand_cfg
        if not hand_cfg.scale > 0:
            raise ConfigError(f"hand.scale={hand_cfg.scale}: must be > 0")
        for key, value, options in (("held_as", hand_cfg.held_as, HELD_AS),
                                    ("collision_shape", hand_cfg.collision_shape, COLLISION_SHAPES)):
            if value not in options:
                raise ConfigError(f"hand.{key}={value!r}: use one of {', '.join(options)}")
        self.dofs = resolve_dofs(hand_cfg)
        tree = scaled_urdf(urdf_path(hand_cfg), float(hand_cfg.scale), bool(hand_cfg.scale_mass))
        self.urdf_joints = {j.get("name"): j.get("type") for j in tree.iter("joint")}
        self._check_joints()
        start_by_name = {j: math.radians(a) for j, a in hand_cfg.start_deg.items()}
        if hand_cfg.thumb.opposition == "fixed":
            start_by_name[hand_cfg.thumb.rotation_dofs.active.joint] = math.radians(hand_cfg.thumb.fixed_opposition_deg)
        driven = {d.joint for d in self.dofs} | {c.joint for c in hand_cfg.couplings}
        self.held_names = [j for j, kind in self.urdf_joints.items() if kind != "fixed" and j not in driven]
        if hand_cfg.held_as == "fixed":
            freeze_joints(tree, {j: start_by_name.get(j, 0.0) for j in self.held_names})
        if hand_cfg.collision_shape == "capsule":
            capsule_shapes(tree)
        self.model: ET.ElementTree = tree
        joints = list(tree.iter("joint"))
        self.child_link = {j.get("name"): j.find("child").get("link") for j in joints}
        self.links = list(self.child_link.values())  # every link but the base, in the file's order
        self.base_link = next(link.get("name") for link in tree.iter("link") if link.get("name") not in self.links)
        self.movable = [j.get("name") for j in joints if j.get("type") != "fixed"]
        self.dof_joints = [d.joint for d in self.dofs]
        self.q_min = np.array([d.q_min for d in self.dofs])
        self.q_max = np.array([d.q_max for d in self.dofs])
        self.start = {j: start_by_name.get(j, 0.0) for j in self.movable}
        self.couplings = [(c.joint, c.master, float(c.ratio)) for c in hand_cfg.couplings]
        slaves = {c[0] for c in self.couplings}
        self.held = [j for j in self.movable if j not in self.dof_joints and j not in slaves]
        # Links behind a held joint, frozen or not: the armature (the controller's reading of the gains)
        # weighs them the same either way, so freezing a joint leaves the mass distribution unchanged.
        self.armature_links = [self.child_link[j] for j in self.movable] + \
            [self.child_link[j] for j in self.held_names if j not in self.movable]
        for key, link in [(f"hand.finger_links.{f}", link) for f, ls in hand_cfg.finger_links.items() for link in ls] + \
                [(f"hand.tips.{f}", link) for f, link in hand_cfg.tips.items()] + \
                [("hand.unreachable_links", link) for link in hand_cfg.unreachable_links if link != self.base_link]:
            if link not in self.links:
                raise ConfigError(f"{key}: link {link!r} is not in {hand_cfg.urdf}")
        for finger in FINGERS:
            if finger not in hand_cfg.tips:
                raise ConfigError(f"hand.tips has no {finger!r}: name its fingertip link")
        self.finger_of_link = {link: finger for finger, links in hand_cfg.finger_links.items() for link in links}
        self.finger_links = {f: list(hand_cfg.finger_links.get(f, [])) for f in FINGERS}
        self.tip_links = [hand_cfg.tips[f] for f in FINGERS]
        for link in hand_cfg.unreachable_links:
            if link in self.finger_of_link:
                raise ConfigError(f"hand.unreachable_links: {link!r} is a link of the "
                                  f"{self.finger_of_link[link]} (hand.finger_links), which touches "
                                  "the object: remove it from the list")
        self.unreachable = list(hand_cfg.unreachable_links)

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
        # Every movable joint is one of: a DOF, a coupled follower of a DOF, or held (all the others).
        dof_of = {d.joint: d.slot for d in self.dofs}
        for i, c in enumerate(cfg.couplings):
            if c.joint in dof_of:
                raise ConfigError(f"hand.couplings[{i}]: joint {c.joint!r} is the DOF {dof_of[c.joint]}: a joint is "
                                  "driven, coupled or held, not two of these")
            if c.master not in dof_of:
                raise ConfigError(f"hand.couplings[{i}].master: joint {c.master!r} is not one of the DOFs "
                                  f"({', '.join(dof_of)}): a coupled joint follows a driven one")

    def out_to_q_des(self, out: np.ndarray) -> np.ndarray:
        """q_des = q_min + out · (q_max − q_min) per DOF (docs/cpg_and_learner.md)."""
        return self.q_min + np.asarray(out) * (self.q_max - self.q_min)
