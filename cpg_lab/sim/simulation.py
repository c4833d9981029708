"""The simulation: one PyBullet client, a hand, a hinged object and the PD controller; runs trials."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.client import closed_on_failure, make_client
from cpg_lab.sim.controller import pd_torque
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.sim.hand import DOF_SLOTS, Hand
from cpg_lab.sim.objects import HingedObject, object_radius, physics_step
from cpg_lab.sim.reward import reward_divisor, reward_of_rotation
from cpg_lab.records import CONTACT_STATES, FINGERS, contact_column, dof_column, force_column, tip_column

SENSING = ("full", "learning")  # what a trial reads besides the law's joints (Simulation.run_trial)
HOLD_FORCE = 50.0  # N·m: the position motors that keep uncontrolled joints still (a constraint, not our PD)
GEAR_ERP = 0.2  # pulls a coupled joint back to ratio × its driver (without it the gear drifts under load)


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

    @property
    def rotation(self) -> float:
        """Net rotation of the object about its hinge over the trial (rad, signed)."""
        return float(self.object_angle[-1])

    def contact_fractions(self) -> dict[str, float]:
        counts = np.bincount(self.contact, minlength=4) / len(self.contact)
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
    """Built from the composed run config (its hand, object, controller and task nodes); `gui` opens
    PyBullet's window on the scene (cpg_lab/sim/client.py)."""

    def __init__(self, cfg, gui: bool = False):
        ctrl, hand_cfg = cfg.controller, cfg.hand
        if not ctrl.control_dt > 0 or hand_cfg.substeps < 1:
            raise ConfigError(f"controller.control_dt={ctrl.control_dt}, hand.substeps={hand_cfg.substeps}: "
                              "need control_dt > 0 and at least one sub-step")
        if not ctrl.gain_scale > 0 or ctrl.armature_factor < 1:
            raise ConfigError(f"controller.gain_scale={ctrl.gain_scale} must be > 0 and "
                              f"controller.armature_factor={ctrl.armature_factor} ≥ 1")
        self.cfg = cfg
        self.steps = int(cfg.task.steps)
        self.substeps = int(hand_cfg.substeps)
        self.physics_dt = physics_step(cfg)
        self.max_velocity = float(ctrl.max_joint_velocity)
        self.max_excursion = math.radians(ctrl.max_range_excursion_deg)
        self.client = c = make_client(self.physics_dt, list(ctrl.gravity), int(ctrl.solver_iterations), gui)
        with closed_on_failure(self):  # the client is made: it is closed if the rest fails
            self.hand = hand = Hand(c, hand_cfg)
            body = hand.body
            for link in range(-1, c.getNumJoints(body)):
                c.changeDynamics(body, link, lateralFriction=float(hand_cfg.friction), linearDamping=0,
                                 angularDamping=0, jointDamping=0)
            for j in hand.behind_joints:  # armature: a reflected motor inertia on every link behind a joint (docs/physics.md)
                inertia = np.asarray(c.getDynamicsInfo(body, j)[2]) * ctrl.armature_factor
                c.changeDynamics(body, j, localInertiaDiagonal=inertia.tolist())
            slaves = [s for s, _, _ in hand.couplings]
            c.setJointMotorControlArray(body, hand.dof_joints + slaves, c.VELOCITY_CONTROL,
                                        forces=[0.0] * (len(hand.dof_joints) + len(slaves)))
            if hand.held:
                c.setJointMotorControlArray(body, hand.held, c.POSITION_CONTROL,
                                            targetPositions=[hand.start[j] for j in hand.held],
                                            forces=[HOLD_FORCE] * len(hand.held))
            for slave, master, ratio in hand.couplings:
                axis = c.getJointInfo(body, slave)[13]
                cid = c.createConstraint(body, master, body, slave, c.JOINT_GEAR, list(axis), [0, 0, 0], [0, 0, 0])
                c.changeConstraint(cid, gearRatio=-1.0 / ratio, maxForce=HOLD_FORCE, erp=GEAR_ERP)
            scale = float(hand_cfg.scale)
            position = np.asarray(hand_cfg.object_anchor) * scale + \
                np.asarray(hand_cfg.object_offset) * object_radius(cfg.object)
            self.object = HingedObject(c, cfg.object, position, self.physics_dt)
            self.reward_divisor = reward_divisor(str(cfg.task.reward_unit), self.steps * ctrl.control_dt)
            for link in hand.unreachable:  # Bullet never tests these pairs (hand.unreachable_links)
                c.setCollisionFilterPair(body, self.object.body, link, 0, enableCollision=0)
            self.kp = np.array([d.kp for d in hand.dofs]) * ctrl.gain_scale
            self.kd = np.array([d.kd for d in hand.dofs]) * ctrl.gain_scale
            self.gravity_compensation = bool(ctrl.gravity_compensation)
            self._movable_pos = {j: k for k, j in enumerate(hand.movable)}
            self._dof_in_movable = [self._movable_pos[j] for j in hand.dof_joints]
            self._zeros = [0.0] * len(hand.movable)
            self._set_start_pose()
            self._check_clearance()
            self._start_state = c.saveState()

    def _check_clearance(self) -> None:
        c = self.client
        c.performCollisionDetection()
        if c.getClosestPoints(self.object.body, self.hand.body, 0.0):
            raise ConfigError(
                f"object {self.cfg.object.name} at {np.round(self.object.position, 4).tolist()} overlaps the "
                f"{self.cfg.hand.name} hand's start pose: move hand.object_anchor / hand.object_offset")

    # -- state -------------------------------------------------------------------------------
    def _set_start_pose(self) -> None:
        c, hand = self.client, self.hand
        for j in hand.movable:
            c.resetJointState(hand.body, j, hand.start[j], 0.0)
        for slave, master, ratio in hand.couplings:
            c.resetJointState(hand.body, slave, hand.start[master] * ratio, 0.0)
        c.resetJointState(self.object.body, 0, 0.0, 0.0)

    def reset(self) -> None:
        """Back to the start state exactly, contact caches included."""
        self.client.restoreState(self._start_state)

    @property
    def scene(self) -> "Simulation":
        """The PyBullet scene that pictures of this simulation are drawn in: its own."""
        return self

    def pose(self, q: dict[str, float], object_angle: float) -> None:
        """Places a recorded state without physics: each DOF slot at its angle (slots missing from `q`
        at the start pose), coupled joints at ratio × their driver, held joints at their start angles,
        the object at `object_angle` (rad from its start). The next trial resets first."""
        c, hand = self.client, self.hand
        self._set_start_pose()
        angles = {j: hand.start[j] for j in hand.movable}
        for dof, j in zip(hand.dofs, hand.dof_joints):
            angles[j] = q.get(dof.slot, angles[j])
            c.resetJointState(hand.body, j, angles[j])
        for slave, master, ratio in hand.couplings:
            c.resetJointState(hand.body, slave, angles[master] * ratio)
        c.resetJointState(self.object.body, 0, object_angle)

    # -- one trial ----------------------------------------------------------------------------
    def run_trial(self, q_des: np.ndarray, record_joints: bool = False, sensing: str = "full") -> TrialRecord:
        """Reset, then track `q_des` (steps × 4, rad, slot order) with the PD law at every sub-step.
        Row k of the record is the state after control step k. With record_joints, `extra['joints']`
        holds every movable joint's angle per step (name → array).

        `sensing` is what is read besides the joints the law needs: "full" (a rollout: fingertips and
        the object's angle at every step) or "learning" (what a learning trial uses: the contacts at
        every step, the object's angle at the end only; fingertips None). The physics is the same, so
        the reward and the contacts are bit-identical between the two (tests/test_physics.py).

        The loop is plain Python over lists with the client's functions bound once: at four DOFs and
        a few µs of physics per sub-step, numpy's per-call cost and BulletClient's per-attribute
        partials would be most of the time (benchmarks/bench_physics.py)."""
        q_des = trial_input(q_des, self.steps, sensing)
        full = sensing == "full"
        self.reset()
        c, hand, body, obj = self.client, self.hand, self.hand.body, self.object.body
        movable, dof_joints, dof_idx = hand.movable, hand.dof_joints, self._dof_in_movable
        zeros, kp, kd = self._zeros, self.kp.tolist(), self.kd.tolist()
        no_gravity = [0.0] * len(dof_idx)
        comp, substeps = self.gravity_compensation, self.substeps
        q_lo = (hand.q_min - self.max_excursion).tolist()
        q_hi = (hand.q_max + self.max_excursion).tolist()
        v_max, finger_of_link, tip_links = self.max_velocity, hand.finger_of_link, hand.tip_links
        get_states, inverse_dynamics = c.getJointStates, c.calculateInverseDynamics
        set_torques, step_physics, torque_mode = c.setJointMotorControlArray, c.stepSimulation, c.TORQUE_CONTROL
        get_joint, get_links, get_contacts = c.getJointState, c.getLinkStates, c.getContactPoints
        angle0 = get_joint(obj, 0)[0]
        qs, torques, angles, tips, forces, joints = [], [], [], [], [], []
        # Only the four DOFs are read; for g(q) the held joints sit at their start angles and the
        # coupled ones at ratio × their driver (both hold to a fraction of a degree, tests/test_physics.py).
        q_all = [hand.start[j] for j in movable]
        couplings = [(self._movable_pos[s], self._movable_pos[m], r) for s, m, r in hand.couplings]
        follower_load = [(dof_joints.index(m), self._movable_pos[s], r) for s, m, r in hand.couplings]
        g = no_gravity
        states = get_states(body, dof_joints)
        for step, target in enumerate(q_des.tolist()):
            for _ in range(substeps):
                q = [s[0] for s in states]
                if comp:
                    for k, x in zip(dof_idx, q):
                        q_all[k] = x
                    for slave, master, ratio in couplings:
                        q_all[slave] = ratio * q_all[master]
                    g_all = inverse_dynamics(body, q_all, zeros, zeros)
                    g = [g_all[k] for k in dof_idx]
                    for dof, slave, ratio in follower_load:  # q_s = r q_m: the master also carries r · g_s
                        g[dof] += ratio * g_all[slave]
                tau = pd_torque(q, [s[1] for s in states], target, kp, kd, g)
                set_torques(body, dof_joints, torque_mode, forces=tau)
                step_physics()
                states = get_states(body, dof_joints)
            # Sensing, once per control step, on the state after it.
            q = [s[0] for s in states]
            for x, lo, hi, s in zip(q, q_lo, q_hi, states):
                if not (lo <= x <= hi and abs(s[1]) <= v_max):
                    self._diverged(step, q, [s[1] for s in states])
            qs.append(q)
            torques.append(tau)
            if full:
                angle = get_joint(obj, 0)[0]
                if not math.isfinite(angle):
                    self._diverged(step, q, [s[1] for s in states])
                angles.append(angle)
                link_states = get_links(body, tip_links)
                tips.append(link_states[0][4] + link_states[1][4])
            f_index = f_thumb = 0.0
            for point in get_contacts(bodyA=obj, bodyB=body):
                finger = finger_of_link.get(point[4])
                if finger == "index":
                    f_index += point[9]
                elif finger == "thumb":
                    f_thumb += point[9]
            forces.append((f_index, f_thumb))
            if record_joints:
                joints.append([s[0] for s in get_states(body, movable)])
        if not full:
            angles.append(get_joint(obj, 0)[0])
            if not math.isfinite(angles[-1]):
                self._diverged(self.steps - 1, q, [s[1] for s in states])
        force_arr = np.asarray(forces)
        tips_arr = np.asarray(tips).reshape(-1, 2, 3) - self.object.position if full else None
        rec = TrialRecord(q_des=q_des.copy(), q=np.asarray(qs), torque=np.asarray(torques),
                          tip_index=tips_arr[:, 0] if full else None, tip_thumb=tips_arr[:, 1] if full else None,
                          contact=((force_arr[:, 0] > 0) + 2 * (force_arr[:, 1] > 0)).astype(np.int8),
                          force_index=force_arr[:, 0], force_thumb=force_arr[:, 1],
                          object_angle=np.asarray(angles) - angle0)
        if record_joints:
            names = {j: n for n, j in hand.joint_index.items()}
            rec.extra["joints"] = {names[j]: np.array(joints)[:, k] for k, j in enumerate(movable)}
        return rec

    def _diverged(self, step: int, q: list[float], qd: list[float]) -> None:
        """One line naming what tripped — NaN, a joint speed, or a DOF pushed past its range — and where."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        past = np.maximum(self.hand.q_min - q, q - self.hand.q_max)
        if not np.all(np.isfinite(q)) or not np.all(np.isfinite(qd)):
            what = "NaN in the joint state"
        elif np.max(np.abs(qd)) > self.max_velocity:
            k = int(np.argmax(np.abs(qd)))
            what = (f"{self.hand.dofs[k].slot} at |q̇| {abs(qd[k]):.0f} rad/s > "
                    f"controller.max_joint_velocity={self.max_velocity}")
        elif np.max(past) > self.max_excursion:
            k = int(np.argmax(past))
            d = self.hand.dofs[k]
            what = (f"{d.slot} pushed {math.degrees(past[k]):.1f}° past its range "
                    f"[{math.degrees(d.q_min):.0f}°, {math.degrees(d.q_max):.0f}°] "
                    f"(> controller.max_range_excursion_deg={math.degrees(self.max_excursion):g})")
        else:
            what = "NaN in the object's angle"
        raise PhysicsDiverged(
            f"physics diverged at step {step}: {what}: lower the physics step (raise hand.substeps, now "
            f"{self.substeps}) or raise controller.armature_factor")

    def reward(self, rec: TrialRecord) -> float:
        """Net rotation, |·| unless task.direction names a sense, in task.reward_unit, × task.reward_scale
        (Sect. 2; docs/cpg_and_learner.md, "The reward")."""
        return self.reward_of(rec.rotation)

    def reward_of(self, rotation: float) -> float:
        """The reward of a trial whose object turned by `rotation` (rad, signed)."""
        task = self.cfg.task
        return reward_of_rotation(rotation, int(task.direction), self.reward_divisor, float(task.reward_scale))

    def close(self) -> None:
        self.client.disconnect()
