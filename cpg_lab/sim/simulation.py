"""The trial runner, the same above every engine (cpg_lab/sim/engine.py): a trial's input checked, its
control periods run, the physics called diverged by one policy, the sensed rows made a TrialRecord,
and the task's reward of it (Sect. 2; docs/cpg_and_learner.md, "The reward")."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cpg_lab.records import (CONTACT_STATES, DOF_SLOTS, FINGERS, contact_column, contact_fractions, dof_column,
                             force_column, tip_column)
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.sim.engine import SENSING, Engine, closed_on_failure
from cpg_lab.model.reward import reward_divisor, reward_of_rotation


@dataclass
class TrialRecord:
    """Per control step of one trial. Angles in rad, torques in N·m, forces in N, positions in m
    relative to the object's centre (the hinge axis is z)."""
    q_des: np.ndarray  # (steps, 4)
    q: np.ndarray  # (steps, 4)
    torque: np.ndarray  # (steps, 4), the law's torque at the step's last physics sub-step
    tip_index: np.ndarray | None  # (steps, 3); None where sensing="learning"
    tip_thumb: np.ndarray | None  # (steps, 3)
    contact: np.ndarray  # (steps,) int8: 0 none, 1 index, 2 thumb, 3 both
    force_index: np.ndarray  # (steps,) summed normal force
    force_thumb: np.ndarray
    object_angle: np.ndarray  # (steps,) unwrapped, 0 at the trial's start; (1,), the end, where sensing="learning"
    extra: dict = field(default_factory=dict)
    object_speed: np.ndarray | None = None  # (steps,) rad/s, where sensed; not a rollout column

    @property
    def rotation(self) -> float:
        """Net rotation of the object about its hinge over the trial (rad, signed)."""
        return float(self.object_angle[-1])

    def contact_fractions(self) -> dict[str, float]:
        counts = contact_fractions(self.contact)
        return {contact_column(name): float(c) for name, c in zip(CONTACT_STATES, counts)}

    def columns(self) -> dict[str, np.ndarray]:
        """Flat named columns, as the rollout files store them (docs/architecture.md)."""
        if self.tip_index is None:
            raise ValueError("a record made with sensing='learning' has no per-step fingertips or angle: "
                             "run the trial with sensing='full' to write it")
        cols: dict[str, np.ndarray] = {}
        for name, arr in (("q_des", self.q_des), ("q", self.q), ("torque", self.torque)):
            for i, slot in enumerate(DOF_SLOTS):
                cols[dof_column(name, slot)] = arr[:, i]
        for finger, arr in zip(FINGERS, (self.tip_index, self.tip_thumb)):
            for i, axis in enumerate("xyz"):
                cols[tip_column(finger, axis)] = arr[:, i]
        cols.update({"contact": self.contact, force_column("index"): self.force_index,
                     force_column("thumb"): self.force_thumb, "object_angle": self.object_angle})
        return cols


def trial_input(q_des, steps: int, sensing: str) -> np.ndarray:
    """A trial's q_des (steps × 4, rad) as floats, and its sensing, checked (ValueError naming what is wrong)."""
    if sensing not in SENSING:
        raise ValueError(f"sensing={sensing!r}: use one of {', '.join(SENSING)}")
    q_des = np.asarray(q_des, dtype=float)
    if q_des.shape != (steps, len(DOF_SLOTS)):
        raise ValueError(f"q_des has shape {q_des.shape}; expected ({steps}, {len(DOF_SLOTS)})")
    if not np.all(np.isfinite(q_des)):
        raise ValueError("q_des holds NaN or inf: check the CPG parameters")
    return q_des


class Simulation:
    """Trials of one engine's scene, and the task's reward (the run config's `task` node)."""

    def __init__(self, engine: Engine):
        self.engine = engine
        self.scene, self.cfg, self.hand = engine.scene, engine.scene.cfg, engine.scene.hand
        self.steps, self.physics_dt, self.substeps = engine.scene.steps, engine.physics_dt, engine.substeps
        with closed_on_failure(engine):
            task = self.cfg.task
            self.reward_divisor = reward_divisor(str(task.reward_unit), self.steps * self.scene.control_dt)
            self.direction, self.reward_scale = int(task.direction), float(task.reward_scale)
        hand, scene = self.hand, self.scene
        self._q_lo, self._q_hi = hand.q_min - scene.max_excursion, hand.q_max + scene.max_excursion

    def run_trial(self, q_des: np.ndarray, record_joints: bool = False, sensing: str = "full") -> TrialRecord:
        """Reset, then track `q_des` (steps × 4, rad, slot order), one control period a row. Row k of the
        record is the state after control step k. With record_joints, `extra['joints']` holds every
        movable joint's angle per step (name → array).

        `sensing` is what is read besides the joints the law needs: "full" (a rollout: fingertips and
        the object's angle at every step) or "learning" (what a learning trial uses: the contacts at
        every step, the object's angle at the end at least; fingertips None). The physics is the same,
        so the reward and the contacts are bit-identical between the two (tests/test_physics.py)."""
        q_des = trial_input(q_des, self.steps, sensing)
        engine = self.engine
        out = engine.reset(sensing)
        angle0 = engine.object_angle()
        step, rows = engine.step, np.empty((self.steps, out.width))
        if record_joints:
            joints = []
            for k, target in enumerate(q_des):
                rows[k] = step(target)
                joints.append(engine.joint_angles())
        else:
            for k, target in enumerate(q_des):
                rows[k] = step(target)
        q, qd = rows[:, out.q], rows[:, out.qd]
        angle = rows[:, out.angle] if out.angle is not None else np.array([engine.object_angle()])
        self.check(rows, q, qd, angle)
        forces = np.stack([rows[:, out.force_index].sum(axis=1), rows[:, out.force_thumb].sum(axis=1)], axis=1)
        full = sensing == "full"
        tips = rows[:, out.tips].reshape(-1, 2, 3) - self.scene.object.position if full else None
        rec = TrialRecord(q_des=q_des.copy(), q=q, torque=rows[:, out.torque],
                          tip_index=tips[:, 0] if full else None, tip_thumb=tips[:, 1] if full else None,
                          contact=((forces[:, 0] > 0) + 2 * (forces[:, 1] > 0)).astype(np.int8),
                          force_index=forces[:, 0], force_thumb=forces[:, 1],
                          object_angle=(angle if full else angle[-1:]) - angle0,
                          object_speed=rows[:, out.omega] if out.omega is not None else None)
        if record_joints:
            table = np.array(joints)
            rec.extra["joints"] = {name: table[:, k] for k, name in enumerate(self.hand.movable)}
        return rec

    # -- the divergence policy -----------------------------------------------------------------
    def check(self, rows: np.ndarray, q: np.ndarray, qd: np.ndarray, angle: np.ndarray, first: int = 0) -> None:
        """The first control period that is not a sound one, if any: a DOF past its range by more than
        controller.max_range_excursion_deg or faster than controller.max_joint_velocity, NaN, or one the
        engine found unsound itself. The object's angle is checked where the engine read it. `first`: the
        trial's period of the first row (a caller stepping one period at a time checks each as it comes)."""
        wild = ~np.all((self._q_lo <= q) & (q <= self._q_hi) & (np.abs(qd) <= self.scene.max_velocity), axis=1)
        finite = np.isfinite(angle)
        if len(angle) == len(wild):
            wild |= ~finite
        elif not finite[-1]:
            wild[-1] = True
        own = self.engine.unsound(rows, first)
        if own is not None:
            wild |= own[0]
        bad = np.flatnonzero(wild)
        if len(bad):
            k = int(bad[0])
            self.diverged(first + k, q[k], qd[k], own[1] if own is not None and own[0][k] else None)

    def diverged(self, step: int, q, qd, reason: str | None = None) -> None:
        """Raises PhysicsDiverged: one line naming what tripped — the engine's `reason`, NaN, a joint
        speed, or a DOF pushed past its range — where, and what of the engine to change."""
        if reason is None:
            reason = self._what_tripped(np.asarray(q, dtype=float), np.asarray(qd, dtype=float))
        raise PhysicsDiverged(f"physics diverged at step {step}: {reason}: {self.engine.step_advice}")

    def _what_tripped(self, q: np.ndarray, qd: np.ndarray) -> str:
        hand, max_velocity, max_excursion = self.hand, self.scene.max_velocity, self.scene.max_excursion
        past = np.maximum(hand.q_min - q, q - hand.q_max)
        if not np.all(np.isfinite(q)) or not np.all(np.isfinite(qd)):
            return "NaN in the joint state"
        if np.max(np.abs(qd)) > max_velocity:
            k = int(np.argmax(np.abs(qd)))
            return f"{hand.dofs[k].slot} at |q̇| {abs(qd[k]):.0f} rad/s > controller.max_joint_velocity={max_velocity}"
        if np.max(past) > max_excursion:
            k = int(np.argmax(past))
            d = hand.dofs[k]
            return (f"{d.slot} pushed {math.degrees(past[k]):.1f}° past its range "
                    f"[{math.degrees(d.q_min):.0f}°, {math.degrees(d.q_max):.0f}°] "
                    f"(> controller.max_range_excursion_deg={math.degrees(max_excursion):g})")
        return "NaN in the object's angle"

    # -- the task's reward ---------------------------------------------------------------------
    def reward(self, rec: TrialRecord) -> float:
        """Net rotation, |·| unless task.direction names a sense, in task.reward_unit, × task.reward_scale
        (Sect. 2; docs/cpg_and_learner.md, "The reward")."""
        return self.reward_of(rec.rotation)

    def reward_of(self, rotation: float) -> float:
        """The reward of a trial whose object turned by `rotation` (rad, signed)."""
        return reward_of_rotation(rotation, self.direction, self.reward_divisor, self.reward_scale)

    def picture(self):
        """The engine's picture of its scene (cpg_lab/sim/picture.py)."""
        return self.engine.picture()

    def close(self) -> None:
        self.engine.close()
