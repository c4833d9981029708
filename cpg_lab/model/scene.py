"""The scene both engines build, as plain data read from the composed config: the hand, the object on
its hinge where the hand holds it, and the values of the PD law (Eq 13, docs/physics.md) and of a
trial that are the same on every engine."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cpg_lab.config.errors import ConfigError
from cpg_lab.model.hand import Hand
from cpg_lab.model.objects import HingedObject, object_radius


@dataclass(frozen=True)
class Scene:
    cfg: Any  # the composed run config it was read from
    hand: Hand
    object: HingedObject
    steps: int  # control steps per trial (task.steps)
    control_dt: float  # s
    kp: np.ndarray  # (4,) N·m/rad: the paper's gains × controller.gain_scale
    kd: np.ndarray  # (4,) N·m·s/rad
    gravity: tuple[float, float, float]
    gravity_compensation: bool
    armature_factor: float
    max_velocity: float  # rad/s: faster is diverged physics
    max_excursion: float  # rad past a DOF's range: further is diverged physics

    @classmethod
    def of(cls, cfg) -> "Scene":
        """The scene of a composed run config, checked: one ConfigError line naming the key."""
        ctrl, hand_cfg = cfg.controller, cfg.hand
        if not ctrl.gain_scale > 0 or ctrl.armature_factor < 1:
            raise ConfigError(f"controller.gain_scale={ctrl.gain_scale} must be > 0 and "
                              f"controller.armature_factor={ctrl.armature_factor} ≥ 1")
        hand = Hand(hand_cfg)
        position = np.asarray(hand_cfg.object_anchor) * float(hand_cfg.scale) + \
            np.asarray(hand_cfg.object_offset) * object_radius(cfg.object)
        return cls(cfg, hand, HingedObject.of(cfg.object, position), int(cfg.task.steps), float(ctrl.control_dt),
                   np.array([d.kp for d in hand.dofs]) * ctrl.gain_scale,
                   np.array([d.kd for d in hand.dofs]) * ctrl.gain_scale,
                   tuple(float(g) for g in ctrl.gravity), bool(ctrl.gravity_compensation),
                   float(ctrl.armature_factor), float(ctrl.max_joint_velocity),
                   math.radians(ctrl.max_range_excursion_deg))

    def overlap_error(self) -> ConfigError:
        """What an engine raises when the object overlaps the hand's start pose."""
        return ConfigError(
            f"object {self.cfg.object.name} at {np.round(self.object.position, 4).tolist()} overlaps the "
            f"{self.cfg.hand.name} hand's start pose: move hand.object_anchor / hand.object_offset")
