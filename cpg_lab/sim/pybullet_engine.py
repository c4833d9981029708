"""The scene on PyBullet (the default engine): one client (cpg_lab/sim/client.py), the hand's URDF
model, the object on its hinge, and Eq 13 as explicit joint torque recomputed at every physics
sub-step (docs/physics.md). Its own settings (`physics.pybullet`): `substeps.<hand>` physics steps per
control period and `solver_iterations`.

The hinge's Coulomb friction is a velocity motor at target 0 whose force is capped at
`object.hinge_friction`, so it stops the object and holds it without overshoot at any step; its
damping is PyBullet's `jointDamping`, an explicit torque −c·ω (docs/physics.md, "The objects").
"""
from __future__ import annotations

import dataclasses
import math
import os
import tempfile

import numpy as np

from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.client import make_client
from cpg_lab.model.controller import pd_torque
from cpg_lab.sim.engine import Readout, closed_on_failure
from cpg_lab.model.objects import HingedObject, validate_hinge
from cpg_lab.model.scene import Scene

HOLD_FORCE = 50.0  # N·m: the position motors that keep uncontrolled joints still (a constraint, not our PD)
GEAR_ERP = 0.2  # pulls a coupled joint back to ratio × its driver (without it the gear drifts under load)
# A row of one control period: q, q̇, torque (4 each), the fingers' summed normal forces, and where a
# trial senses in full the object's angle and speed and the two fingertips.
LEARNING_READOUT = Readout(width=14, q=np.arange(0, 4), qd=np.arange(4, 8), torque=np.arange(8, 12),
                           force_index=np.array([12]), force_thumb=np.array([13]))
FULL_READOUT = dataclasses.replace(LEARNING_READOUT, width=22, angle=14, omega=15, tips=np.arange(16, 22))


def load_object(client, obj: HingedObject, physics_dt: float) -> int:
    """The object's body: a fixed base at its position and one link on a continuous joint about world
    z, stepped every `physics_dt` seconds (the damper's stability depends on it: validate_hinge)."""
    validate_hinge(obj, obj.hinge_inertia, physics_dt)
    s, h = obj.size, obj.height
    if obj.shape == "sphere":
        shape = dict(shapeType=client.GEOM_SPHERE, radius=s)
    elif obj.shape == "cylinder":
        shape = dict(shapeType=client.GEOM_CYLINDER, radius=s, height=h)
    else:
        shape = dict(shapeType=client.GEOM_BOX, halfExtents=[s / 2] * 3)
    col = client.createCollisionShape(**shape)
    vis = _visual(client, shape, s, h)
    body = client.createMultiBody(
        baseMass=0, basePosition=obj.position.tolist(),
        linkMasses=[obj.mass], linkCollisionShapeIndices=[col], linkVisualShapeIndices=[vis],
        linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
        linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
        linkParentIndices=[0], linkJointTypes=[client.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1]])
    # The friction motor: target speed 0, at most hinge_friction N·m (0: a free hinge; PyBullet's
    # default motor force would lock it). PyBullet's default damping is replaced by ours.
    client.setJointMotorControl2(body, 0, client.VELOCITY_CONTROL, targetVelocity=0.0, force=obj.hinge_friction)
    client.changeDynamics(body, 0, localInertiaDiagonal=obj.inertia.tolist(), linearDamping=0,
                          angularDamping=0, jointDamping=obj.hinge_damping, lateralFriction=obj.friction)
    return body


def _visual(client, shape: dict, s: float, h: float) -> int:
    """The shape in sand, crossed by two thin bands through the hinge axis — dark in the plane of its
    angle 0, white a quarter turn on — that stand just proud of its surface, so that a picture from
    any side shows it turning. Visual only: the collision shape is `shape`."""
    from cpg_lab.model.objects import ANGLE_ZERO_RGBA, OBJECT_RGBA, QUARTER_TURN_RGBA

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


class PyBulletEngine:
    """The Engine protocol (cpg_lab/sim/engine.py) on one PyBullet client; `gui` opens PyBullet's window."""

    @classmethod
    def of(cls, cfg, gui: bool = False) -> "PyBulletEngine":
        """Built from a composed run config: its scene and PyBullet's own two settings (physics.pybullet)."""
        ctrl, own, key = cfg.controller, cfg.physics.pybullet, f"physics.pybullet.substeps.{cfg.hand.name}"
        substeps = own.substeps.get(str(cfg.hand.name))
        if substeps is None:
            raise ConfigError(f"{key} is not set: give the {cfg.hand.name} hand its PyBullet sub-steps "
                              "(conf/physics/pybullet.yaml)")
        if not ctrl.control_dt > 0 or substeps < 1:
            raise ConfigError(f"controller.control_dt={ctrl.control_dt}, {key}={substeps}: "
                              "need control_dt > 0 and at least one sub-step")
        return cls(Scene.of(cfg), int(substeps), int(own.solver_iterations), gui, key)

    def __init__(self, scene: Scene, substeps: int, solver_iterations: int, gui: bool = False,
                 substeps_key: str = "physics.pybullet.substeps"):
        self.scene, self.cfg, hand = scene, scene.cfg, scene.hand
        self.substeps = substeps
        self.physics_dt = scene.control_dt / substeps
        self.step_advice = (f"lower the physics step (raise {substeps_key}, now {substeps}) or raise "
                            "controller.armature_factor")
        self.client = c = make_client(self.physics_dt, list(scene.gravity), solver_iterations, gui)
        with closed_on_failure(self):  # the client is made: it is closed if the rest fails
            with tempfile.TemporaryDirectory() as tmp:
                file = os.path.join(tmp, "hand.urdf")
                hand.model.write(file)
                self.body = body = c.loadURDF(file, useFixedBase=True, flags=c.URDF_USE_INERTIA_FROM_FILE)
            info = [c.getJointInfo(body, i) for i in range(c.getNumJoints(body))]
            self.joint_index = {i[1].decode(): i[0] for i in info}
            self.link_index = {i[12].decode(): i[0] for i in info}
            self.movable = [self.joint_index[j] for j in hand.movable]
            self.dof_joints = [self.joint_index[j] for j in hand.dof_joints]
            self.couplings = [(self.joint_index[s], self.joint_index[m], r) for s, m, r in hand.couplings]
            self.held = [self.joint_index[j] for j in hand.held]
            self.start = {self.joint_index[j]: a for j, a in hand.start.items()}
            self.finger_of_link = {self.link_index[link]: f for link, f in hand.finger_of_link.items()}
            self.tip_links = [self.link_index[link] for link in hand.tip_links]
            for link in range(-1, c.getNumJoints(body)):
                c.changeDynamics(body, link, lateralFriction=float(hand.cfg.friction), linearDamping=0,
                                 angularDamping=0, jointDamping=0)
            for j in [self.link_index[link] for link in hand.armature_links]:  # a reflected motor inertia (docs/physics.md)
                inertia = np.asarray(c.getDynamicsInfo(body, j)[2]) * scene.armature_factor
                c.changeDynamics(body, j, localInertiaDiagonal=inertia.tolist())
            slaves = [s for s, _, _ in self.couplings]
            c.setJointMotorControlArray(body, self.dof_joints + slaves, c.VELOCITY_CONTROL,
                                        forces=[0.0] * (len(self.dof_joints) + len(slaves)))
            if self.held:
                c.setJointMotorControlArray(body, self.held, c.POSITION_CONTROL,
                                            targetPositions=[self.start[j] for j in self.held],
                                            forces=[HOLD_FORCE] * len(self.held))
            for slave, master, ratio in self.couplings:
                axis = c.getJointInfo(body, slave)[13]
                cid = c.createConstraint(body, master, body, slave, c.JOINT_GEAR, list(axis), [0, 0, 0], [0, 0, 0])
                c.changeConstraint(cid, gearRatio=-1.0 / ratio, maxForce=HOLD_FORCE, erp=GEAR_ERP)
            self.object_body = load_object(c, scene.object, self.physics_dt)
            for link in hand.unreachable:  # Bullet never tests these pairs (hand.unreachable_links)
                c.setCollisionFilterPair(body, self.object_body, self.link_id(link), 0, enableCollision=0)
            self._set_start_pose()
            c.performCollisionDetection()
            if c.getClosestPoints(self.object_body, body, 0.0):
                raise scene.overlap_error()
            self._start_state = c.saveState()
            self._picture = None
            self._states: list = [None]  # the DOFs' joint states after the last physics step (reset reads them)
            self.step = self._stepper(True)

    def link_id(self, name: str) -> int:
        """PyBullet's index of a link by name; the base link is −1."""
        return -1 if name == self.scene.hand.base_link else self.link_index[name]

    # -- state --------------------------------------------------------------------------------
    def _set_start_pose(self) -> None:
        c, body = self.client, self.body
        for j in self.movable:
            c.resetJointState(body, j, self.start[j], 0.0)
        for slave, master, ratio in self.couplings:
            c.resetJointState(body, slave, self.start[master] * ratio, 0.0)
        c.resetJointState(self.object_body, 0, 0.0, 0.0)

    def reset(self, sensing: str = "full") -> Readout:
        """Back to the start state exactly, contact caches included."""
        self.client.restoreState(self._start_state)
        self._states[0] = self.client.getJointStates(self.body, self.dof_joints)
        self.step = self._stepper(sensing == "full")
        return FULL_READOUT if sensing == "full" else LEARNING_READOUT

    def object_angle(self) -> float:
        """The hinge angle, unwrapped (PyBullet keeps counting past 2π)."""
        return self.client.getJointState(self.object_body, 0)[0]

    def joint_angles(self) -> list[float]:
        return [s[0] for s in self.client.getJointStates(self.body, self.movable)]

    def unsound(self, rows: np.ndarray, first: int = 0) -> None:
        """PyBullet has no check of its own: the runner's bounds are all there is."""
        return None

    def pose(self, q: dict[str, float], object_angle: float) -> None:
        """Places a recorded state without physics: each DOF slot at its angle (slots missing from `q`
        at the start pose), coupled joints at ratio × their driver, held joints at their start angles,
        the object at `object_angle` (rad from its start). The next trial resets first."""
        c, body = self.client, self.body
        self._set_start_pose()
        angles = {j: self.start[j] for j in self.movable}
        for dof, j in zip(self.scene.hand.dofs, self.dof_joints):
            angles[j] = q.get(dof.slot, angles[j])
            c.resetJointState(body, j, angles[j])
        for slave, master, ratio in self.couplings:
            c.resetJointState(body, slave, angles[master] * ratio)
        c.resetJointState(self.object_body, 0, object_angle)

    # -- one control period -------------------------------------------------------------------
    def _stepper(self, full: bool):
        """`step` for one sensing, the client's functions bound once a trial: at four DOFs and a few µs
        of physics per sub-step, numpy's per-call cost and BulletClient's per-attribute partials would be
        most of the time (benchmarks/bench_physics.py). PD law at every sub-step; sensing once, on the
        state after the period."""
        scene, c, body, obj = self.scene, self.client, self.body, self.object_body
        movable, dof_joints = self.movable, self.dof_joints
        movable_pos = {j: k for k, j in enumerate(movable)}
        dof_idx = [movable_pos[j] for j in dof_joints]
        zeros, kp, kd = [0.0] * len(movable), scene.kp.tolist(), scene.kd.tolist()
        comp, substeps = scene.gravity_compensation, self.substeps
        finger_of_link, tip_links = self.finger_of_link, self.tip_links
        get_states, inverse_dynamics = c.getJointStates, c.calculateInverseDynamics
        set_torques, step_physics, torque_mode = c.setJointMotorControlArray, c.stepSimulation, c.TORQUE_CONTROL
        get_joint, get_links, get_contacts = c.getJointState, c.getLinkStates, c.getContactPoints
        # Only the four DOFs are read; for g(q) the held joints sit at their start angles and the
        # coupled ones at ratio × their driver (both hold to a fraction of a degree, tests/test_physics.py).
        q_all = [self.start[j] for j in movable]
        couplings = [(movable_pos[s], movable_pos[m], r) for s, m, r in self.couplings]
        follower_load = [(dof_joints.index(m), movable_pos[s], r) for s, m, r in self.couplings]
        no_gravity = [0.0] * len(dof_idx)
        held = self._states

        def step(q_des) -> list[float]:
            target = q_des.tolist()
            states, g = held[0], no_gravity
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
            held[0] = states
            f_index = f_thumb = 0.0
            for point in get_contacts(bodyA=obj, bodyB=body):
                finger = finger_of_link.get(point[4])
                if finger == "index":
                    f_index += point[9]
                elif finger == "thumb":
                    f_thumb += point[9]
            row = [s[0] for s in states] + [s[1] for s in states] + tau + [f_index, f_thumb]
            if full:
                row += get_joint(obj, 0)[:2]
                link_states = get_links(body, tip_links)
                row += link_states[0][4] + link_states[1][4]
            return row
        return step

    # -- pictures and closing -----------------------------------------------------------------
    def picture(self):
        from cpg_lab.sim.picture import Picture
        if self._picture is None:
            self._picture = Picture(self)
        return self._picture

    def close(self) -> None:
        self.client.disconnect()
