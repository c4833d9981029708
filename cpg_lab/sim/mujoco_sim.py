"""The simulation on MuJoCo: the same hand (the very URDF model cpg_lab/sim/hand.py loads into PyBullet),
object, PD law and records as cpg_lab/sim/simulation.py, stepped by MuJoCo (docs/physics.md, "MuJoCo").

What the two engines share is read from one place: the hand's DOFs, start pose, couplings, held joints,
finger links and the object's placement come from cpg_lab.sim.hand.Hand and cpg_lab.sim.objects, loaded
once into a PyBullet scene that is never stepped; that scene also checks the placement (one line, as on
PyBullet), and it is the `scene` that pictures are drawn in (cpg_lab/sim/picture.py), so both engines'
pictures come from the same renderer.

Eq 13 becomes one position actuator per DOF, force = Kp (q_des − q) − Kd q̇ (the controller's gain
reading, docs/physics.md), with g(q) as MuJoCo's gravity compensation of the hand's bodies; the
implicitfast integrator takes the −Kd q̇ term implicitly. Coupled joints and held joints are joint
equality constraints, the object's hinge a MuJoCo hinge with `damping` (object.hinge_damping) and
`frictionloss` (object.hinge_friction, a Coulomb torque in N·m), its friction row as hard as MuJoCo
allows (physics.hinge_friction_solref, physics.hinge_friction_solimp), so that it holds below its bound
as PyBullet's does (docs/physics.md, "MuJoCo").
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from cpg_lab import exact
from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.client import closed_on_failure
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.sim.objects import object_mass_and_inertia, validate_object
from cpg_lab.sim.simulation import Simulation, TrialRecord, trial_input

# Collision bits: the hand touches the object (and a test's walls), never itself (as on PyBullet).
HAND_BITS = dict(contype=1, conaffinity=2)
OBJECT_BITS = dict(contype=2, conaffinity=1)
# run_trial splits a step into mj_step2 and mj_step1, which MuJoCo's RK4 does not support.
INTEGRATORS = ("euler", "implicit", "implicitfast")
CONTACTS_PER_LINK = 4  # contacts a finger link's sensor reports (a capsule on a box touches at ≤ 2)
MUJOCO_WARNINGS: list[str] = []  # this process's MuJoCo warnings, latest last (see below)


def _keep_warning(message: str) -> None:
    MUJOCO_WARNINGS[:] = MUJOCO_WARNINGS[-9:] + [message]


# Unhandled, MuJoCo prints each warning and appends it to MUJOCO_LOG.TXT in the working directory; the
# one a trial can raise (unusable accelerations) becomes PhysicsDiverged's one line instead.
mujoco.set_mju_user_warning(_keep_warning)


def pybullet_scene_config(cfg):
    """The run config with PyBullet's step and solver set (to 1) and a free hinge: the scene is loaded,
    never stepped, so PyBullet's limit on an explicit hinge damper's step does not apply (MuJoCo takes
    the hinge's damping implicitly)."""
    scene = cfg.copy()
    scene.hand.substeps = 1
    scene.controller.solver_iterations = 1
    scene.object.hinge_damping = 0.0
    scene.object.hinge_friction = 0.0
    return scene


def joint_axis_inertia(model, data, joint: int, links: set[str]) -> float:
    """The rotational inertia about `joint`'s axis of the `links` it moves, each about its own centre of
    mass (the part PyBullet multiplies by controller.armature_factor), in the current pose."""
    axis = data.xaxis[joint]
    root = model.jnt_bodyid[joint]
    total = 0.0
    for body in range(model.nbody):
        if model.body(body).name not in links:
            continue
        b = body
        while b > root:
            b = model.body_parentid[b]
        if b != root:
            continue
        rot = data.ximat[body].reshape(3, 3)
        local = exact.matvec(rot.T, axis)
        total += exact.vecdot(local**2, model.body_inertia[body])
    return total


class MujocoSimulation:
    """Built from the composed run config (hand, object, controller, task and physics nodes)."""

    def __init__(self, cfg, gui: bool = False):
        ctrl, hand_cfg, phys = cfg.controller, cfg.hand, cfg.physics
        self.timestep_key = key = f"physics.timestep.{hand_cfg.name}"
        dt = phys.timestep.get(str(hand_cfg.name))
        if dt is None:
            raise ConfigError(f"{key} is not set: give the {hand_cfg.name} hand its MuJoCo step "
                              "(conf/physics/mujoco.yaml)")
        if not dt > 0 or not math.isclose(ctrl.control_dt / dt, round(ctrl.control_dt / dt), rel_tol=1e-9):
            raise ConfigError(f"{key}={dt}: must be > 0 and divide controller.control_dt={ctrl.control_dt}")
        for key, names in (("integrator", INTEGRATORS), ("solver", ("newton", "cg", "pgs")),
                           ("cone", ("pyramidal", "elliptic"))):
            if str(phys[key]).lower() not in names:
                raise ConfigError(f"physics.{key}={phys[key]!r}: use one of {', '.join(names)}")
        validate_object(cfg.object)
        self.cfg = cfg
        self.scene = Simulation(pybullet_scene_config(cfg), gui)  # validates hand, object and placement; pictures
        with closed_on_failure(self):  # the scene's client is made: it is closed if the rest fails
            self.hand, self.object = self.scene.hand, self.scene.object
            self.steps = int(cfg.task.steps)
            self.substeps = int(round(ctrl.control_dt / dt))
            self.physics_dt = float(dt)
            self.max_velocity = float(ctrl.max_joint_velocity)
            self.max_excursion = math.radians(ctrl.max_range_excursion_deg)
            self.kp = np.array([d.kp for d in self.hand.dofs]) * ctrl.gain_scale
            self.kd = np.array([d.kd for d in self.hand.dofs]) * ctrl.gain_scale
            self.spec = self._spec()
            self.model = self._compile()
            self.data = mujoco.MjData(self.model)
            self._index()
        self.reset()

    # -- the model ----------------------------------------------------------------------------
    def _names(self) -> dict[int, str]:
        return {j: n for n, j in self.hand.joint_index.items()}

    def _spec(self) -> mujoco.MjSpec:
        cfg, hand = self.cfg, self.hand
        hand_cfg, ctrl, phys = cfg.hand, cfg.controller, cfg.physics
        spec = mujoco.MjSpec.from_string(ET.tostring(hand.model.getroot(), encoding="unicode"))
        # Every URDF link stays a body (welded where its joint is fixed), so that the armature can weigh
        # exactly the links PyBullet's does (`_compile`).
        spec.compiler.fusestatic = False
        opt = spec.option
        opt.timestep = self.physics_dt
        opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{str(phys.integrator).upper()}")
        opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{str(phys.solver).upper()}")
        opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{str(phys.cone).upper()}")
        opt.iterations, opt.ls_iterations = int(phys.iterations), int(phys.ls_iterations)
        opt.tolerance, opt.impratio = float(phys.tolerance), float(phys.impratio)
        opt.gravity = list(ctrl.gravity)
        names = self._names()
        unreachable = set(hand_cfg.unreachable_links)  # never tested against the object, as on PyBullet
        for geom in spec.geoms:
            reach = geom.parent.name not in unreachable
            geom.contype, geom.conaffinity = (HAND_BITS["contype"], HAND_BITS["conaffinity"]) if reach else (0, 0)
            geom.friction = [float(hand_cfg.friction), 0.0, 0.0]
            geom.solref, geom.solimp = list(phys.solref), list(phys.solimp)
        for joint in spec.joints:
            joint.solref_limit = list(phys.limit_solref)
        for body in spec.bodies[1:]:  # every hand body (the first is the world)
            body.gravcomp = 1.0 if ctrl.gravity_compensation else 0.0
        for finger in ("index", "thumb"):
            spec.body(hand_cfg.tips[finger]).add_site(name=f"tip.{finger}")
        for dof, kp, kd in zip(hand.dofs, self.kp.tolist(), self.kd.tolist()):
            spec.add_actuator(name=dof.slot, trntype=mujoco.mjtTrn.mjTRN_JOINT, target=dof.joint,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0] * 9,
                              biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0, -kp, -kd] + [0] * 7)
        self._add_sensors(spec)
        for slave, master, ratio in hand.couplings:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=names[slave], name2=names[master],
                              data=[0.0, ratio] + [0.0] * 10, solref=list(phys.equality_solref),
                              solimp=list(phys.equality_solimp))
        for j in hand.held:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=names[j],
                              data=[hand.start[j]] + [0.0] * 11, solref=list(phys.equality_solref),
                              solimp=list(phys.equality_solimp))
        self._add_object(spec)
        return spec

    def _add_sensors(self, spec: mujoco.MjSpec) -> None:
        """What a trial records, as MuJoCo sensors in this order (their layout: `_index`): per DOF its
        angle, velocity and the law's torque (the actuator's force plus g(q), which `actgravcomp` routes
        through the DOF's joint), the hinge angle, both fingertips, the clock, and per finger link the
        contacts with the object (each contact's force in its frame, the normal first)."""
        S, O = mujoco.mjtSensor, mujoco.mjtObj
        joint = dict(objtype=O.mjOBJ_JOINT)
        for kind in (S.mjSENS_JOINTPOS, S.mjSENS_JOINTVEL, S.mjSENS_JOINTACTFRC):
            for dof in self.hand.dofs:
                spec.add_sensor(type=kind, objname=dof.joint, **joint)
        for dof in self.hand.dofs:
            spec.joint(dof.joint).actgravcomp = bool(self.cfg.controller.gravity_compensation)
        spec.add_sensor(type=S.mjSENS_JOINTPOS, objname="hinge", **joint)
        for finger in ("index", "thumb"):
            spec.add_sensor(type=S.mjSENS_FRAMEPOS, objtype=O.mjOBJ_SITE, objname=f"tip.{finger}")
        spec.add_sensor(type=S.mjSENS_CLOCK)
        force = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
        for finger in ("index", "thumb"):
            for link in self.cfg.hand.finger_links.get(finger, []):
                spec.add_sensor(type=S.mjSENS_CONTACT, objtype=O.mjOBJ_BODY, objname=link, reftype=O.mjOBJ_BODY,
                                refname="object", intprm=[force, 0, CONTACTS_PER_LINK])

    def _add_object(self, spec: mujoco.MjSpec) -> None:
        obj_cfg, hand_cfg = self.cfg.object, self.cfg.hand
        s = float(obj_cfg.size)
        h = float(obj_cfg.height) if obj_cfg.height is not None else 2 * s
        mass, inertia = object_mass_and_inertia(obj_cfg)
        body = spec.worldbody.add_body(name="object", pos=self.object.position.tolist(), mass=mass,
                                       inertia=inertia.tolist(), ipos=[0, 0, 0], iquat=[1, 0, 0, 0],
                                       explicitinertial=True)
        phys = self.cfg.physics
        body.add_joint(name="hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                       damping=float(obj_cfg.hinge_damping), frictionloss=float(obj_cfg.hinge_friction),
                       solref_friction=list(phys.hinge_friction_solref),
                       solimp_friction=list(phys.hinge_friction_solimp))
        kind, size = {"sphere": (mujoco.mjtGeom.mjGEOM_SPHERE, [s, 0, 0]),
                      "cylinder": (mujoco.mjtGeom.mjGEOM_CYLINDER, [s, h / 2, 0]),
                      "cube": (mujoco.mjtGeom.mjGEOM_BOX, [s / 2] * 3)}[obj_cfg.shape]
        # The higher priority makes a contact's friction the object's: PyBullet multiplies the two.
        body.add_geom(name="object", type=kind, size=size, priority=1, **OBJECT_BITS,
                      friction=[float(obj_cfg.friction) * float(hand_cfg.friction), 0.0, 0.0],
                      solref=list(phys.solref), solimp=list(phys.solimp),
                      mass=0.0, density=0.0)

    def _compile(self) -> mujoco.MjModel:
        """Compiled twice: once to measure each joint's inertia at the start pose, then with armature
        = (controller.armature_factor − 1) × that inertia, so that the joint-space inertia at the start
        pose is PyBullet's (whose links' inertias are × armature_factor; docs/physics.md, "MuJoCo")."""
        model = self.spec.compile()
        data = mujoco.MjData(model)
        data.qpos[:] = self._start_qpos(model)
        mujoco.mj_kinematics(model, data)
        factor = float(self.cfg.controller.armature_factor) - 1.0
        names = self._names()
        link_names = {j: n for n, j in self.hand.link_index.items()}
        scaled = {link_names[j] for j in self.hand.behind_joints}  # the links PyBullet's armature weighs
        for j in self.hand.movable:
            jid = model.joint(names[j]).id
            self.spec.joint(names[j]).armature = factor * joint_axis_inertia(model, data, jid, scaled)
        return self.spec.compile()

    def _start_qpos(self, model) -> np.ndarray:
        hand, names = self.hand, self._names()
        qpos = np.zeros(model.nq)
        for j in hand.movable:
            qpos[model.joint(names[j]).qposadr[0]] = hand.start[j]
        for slave, master, ratio in hand.couplings:
            qpos[model.joint(names[slave]).qposadr[0]] = ratio * hand.start[master]
        return qpos

    def _index(self) -> None:
        m, hand, names = self.model, self.hand, self._names()
        self._dof_qpos = np.array([m.joint(d.joint).qposadr[0] for d in hand.dofs])
        self._dof_qvel = np.array([m.joint(d.joint).dofadr[0] for d in hand.dofs])
        self._movable_qpos = np.array([m.joint(names[j]).qposadr[0] for j in hand.movable])
        self._hinge_qpos = m.joint("hinge").qposadr[0]
        self._object_geom = m.geom("object").id
        self._columns = self._sensor_columns(m)
        self._qpos0 = self._start_qpos(m)

    def _sensor_columns(self, m) -> dict[str, np.ndarray]:
        """Where each recorded quantity sits in `sensordata` (the order of `_add_sensors`)."""
        adr, dim = m.sensor_adr, m.sensor_dim
        span = lambda first, n: np.concatenate([np.arange(adr[i], adr[i] + dim[i]) for i in range(first, first + n)])
        cols = {"q": span(0, 4), "qd": span(4, 4), "torque": span(8, 4), "angle": span(12, 1)[0],
                "tips": span(13, 2), "clock": span(15, 1)[0]}
        first = 16
        for finger in ("index", "thumb"):
            n = len(self.cfg.hand.finger_links.get(finger, []))
            # Each contact's three force components, the normal first: the normals are every third.
            cols[f"force.{finger}"] = span(first, n)[0::3] if n else np.zeros(0, dtype=int)
            first += n
        return cols

    # -- state --------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the start state exactly (mj_resetData clears warm starts and contacts too)."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self._qpos0
        mujoco.mj_forward(m, d)

    def object_angle(self) -> float:
        """The hinge angle, unwrapped (a MuJoCo hinge keeps counting past 2π)."""
        return float(self.data.qpos[self._hinge_qpos])

    # -- one trial ----------------------------------------------------------------------------
    def run_trial(self, q_des: np.ndarray, record_joints: bool = False, sensing: str = "full") -> TrialRecord:
        """Reset, then track `q_des` (steps × 4, rad, slot order): the actuators' targets are set once per
        control step and MuJoCo takes `substeps` steps of its timestep. Row k of the record is the state
        after control step k (angles, velocities, fingertips, the clock), with the torques and contact
        forces of its last sub-step, as on PyBullet; `extra['joints']` as on PyBullet.

        A control step is mj_step2 (finishing the sub-step begun at the last row), substeps − 1 whole
        mj_steps, and mj_step1 (the new state's positions, velocities and their sensors): the same
        arithmetic as mj_step, with the state's sensors read after it. One copy of `sensordata` per
        control step is all the Python there is (benchmarks/bench_engines.py). `sensing` as on PyBullet:
        "learning" leaves out the fingertips and keeps the object's angle at the end only (the sensors
        are read alike, so it costs the same here)."""
        q_des = trial_input(q_des, self.steps, sensing)
        self.reset()
        m, d = self.model, self.data
        steps, whole = self.steps, self.substeps - 1
        rows = np.empty((steps, m.nsensordata))
        joints = np.empty((steps, len(self._movable_qpos))) if record_joints else None
        step1, step2, step_n, ctrl, sensordata, qpos = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_step, \
            d.ctrl, d.sensordata, d.qpos
        angle0 = float(qpos[self._hinge_qpos])
        for step in range(steps):
            ctrl[:] = q_des[step]
            step2(m, d)
            if whole:
                step_n(m, d, whole)
            step1(m, d)
            rows[step] = sensordata
            if record_joints:
                joints[step] = qpos[self._movable_qpos]
        col = self._columns
        q, qd, angle = rows[:, col["q"]], rows[:, col["qd"]], rows[:, col["angle"]]
        self._check(rows[:, col["clock"]], q, qd, angle)
        tips = rows[:, col["tips"]].reshape(steps, 2, 3) - self.object.position
        forces = np.stack([rows[:, col[f"force.{f}"]].sum(axis=1) for f in ("index", "thumb")], axis=1)
        full = sensing == "full"
        rec = TrialRecord(q_des=q_des.copy(), q=q, torque=rows[:, col["torque"]],
                          tip_index=tips[:, 0] if full else None, tip_thumb=tips[:, 1] if full else None,
                          contact=((forces[:, 0] > 0) + 2 * (forces[:, 1] > 0)).astype(np.int8),
                          force_index=forces[:, 0], force_thumb=forces[:, 1],
                          object_angle=(angle if full else angle[-1:]) - angle0)
        if record_joints:
            names = self._names()
            rec.extra["joints"] = {names[j]: joints[:, k] for k, j in enumerate(self.hand.movable)}
        return rec

    def _check(self, clock: np.ndarray, q: np.ndarray, qd: np.ndarray, angle: np.ndarray) -> None:
        """The first step that is not a sound one, if any: MuJoCo reset itself there (it does when its
        accelerations are unusable: the clock starts again), or a joint ran away or left its range."""
        lo, hi = self.hand.q_min - self.max_excursion, self.hand.q_max + self.max_excursion
        expected = np.arange(1, len(clock) + 1) * self.substeps * self.physics_dt
        reset = np.abs(clock - expected) > 0.5 * self.physics_dt
        wild = ~(np.all((lo <= q) & (q <= hi) & (np.abs(qd) <= self.max_velocity), axis=1) & np.isfinite(angle))
        bad = np.flatnonzero(reset | wild)
        if len(bad):
            k = int(bad[0])
            self._diverged(k, q[k], qd[k], reset=bool(reset[k]))

    def _diverged(self, step: int, q, qd, reset: bool = False) -> None:
        """One line naming what tripped and where (as on PyBullet), and MuJoCo's knob: physics.timestep."""
        if reset:
            what = f"physics diverged at step {step}: MuJoCo found its accelerations unusable (NaN or huge)"
        else:
            try:
                self.scene._diverged(step, list(q), list(qd))
            except PhysicsDiverged as err:
                what = str(err).split(": lower the physics step")[0]
        raise PhysicsDiverged(f"{what}: lower {self.timestep_key} (now {self.physics_dt:g} s) or raise "
                              "controller.armature_factor")

    def reward(self, rec: TrialRecord) -> float:
        """As on PyBullet (the scene's: the same task node)."""
        return self.scene.reward(rec)

    def close(self) -> None:
        self.scene.close()
