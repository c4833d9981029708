"""The scene on MuJoCo (docs/physics.md, "MuJoCo"): the same hand (the very URDF model of
cpg_lab/model/hand.py), object and PD law as on PyBullet, read from the same Scene
(cpg_lab/model/scene.py); nothing of PyBullet is needed to run it. Its own settings are the `physics`
node (conf/physics/mujoco.yaml).

Eq 13 becomes one position actuator per DOF, force = Kp (q_des − q) − Kd q̇ (the controller's gain
reading, docs/physics.md), with g(q) as MuJoCo's gravity compensation of the hand's bodies; the
implicitfast integrator takes the −Kd q̇ term implicitly. Coupled joints and held joints are joint
equality constraints, the object's hinge a MuJoCo hinge with `damping` (object.hinge_damping) and
`frictionloss` (object.hinge_friction, a Coulomb torque in N·m), its friction row as hard as MuJoCo
allows (physics.mujoco.hinge_friction_solref, physics.mujoco.hinge_friction_solimp), so that it holds below its bound
as PyBullet's does (docs/physics.md, "MuJoCo").

Pictures are drawn through PyBullet's renderer where PyBullet is installed (a PyBullet scene built from
the same Scene, never stepped), so that pictures of both engines compare.
"""
from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from cpg_lab import exact
from cpg_lab.config.errors import ConfigError
from cpg_lab.records import FINGERS
from cpg_lab.sim.engine import PictureUnavailable, Readout, closed_on_failure
from cpg_lab.model.objects import validate_object
from cpg_lab.model.scene import Scene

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



class MujocoEngine:
    """The Engine protocol (cpg_lab/sim/engine.py) on one MuJoCo model; `gui` opens its picture's
    scene in PyBullet's window."""

    @classmethod
    def of(cls, cfg, gui: bool = False) -> "MujocoEngine":
        """Built from a composed run config: its scene and the `physics` node (MuJoCo's own settings)."""
        ctrl, hand_cfg, phys = cfg.controller, cfg.hand, cfg.physics.mujoco
        key = f"physics.mujoco.timestep.{hand_cfg.name}"
        dt = phys.timestep.get(str(hand_cfg.name))
        if dt is None:
            raise ConfigError(f"{key} is not set: give the {hand_cfg.name} hand its MuJoCo step "
                              "(conf/physics/mujoco.yaml)")
        if not dt > 0 or not math.isclose(ctrl.control_dt / dt, round(ctrl.control_dt / dt), rel_tol=1e-9):
            raise ConfigError(f"{key}={dt}: must be > 0 and divide controller.control_dt={ctrl.control_dt}")
        for name, options in (("integrator", INTEGRATORS), ("solver", ("newton", "cg", "pgs")),
                              ("cone", ("pyramidal", "elliptic"))):
            if str(phys[name]).lower() not in options:
                raise ConfigError(f"physics.mujoco.{name}={phys[name]!r}: use one of {', '.join(options)}")
        validate_object(cfg.object)
        return cls(Scene.of(cfg), phys, float(dt), key, gui)

    def __init__(self, scene: Scene, phys, timestep: float, timestep_key: str, gui: bool = False):
        self.scene, self.cfg, self.hand, self.phys = scene, scene.cfg, scene.hand, phys
        self.timestep_key = timestep_key
        self.substeps = int(round(scene.control_dt / timestep))
        self.physics_dt = timestep
        self.step_advice = f"lower {timestep_key} (now {timestep:g} s) or raise controller.armature_factor"
        self._picture_engine = None
        self._picture = None
        self.spec = self._spec()
        self.model = self._compile()
        self.data = mujoco.MjData(self.model)
        self._index()
        self.reset()
        self._check_placement()
        if gui:
            with closed_on_failure(self):
                self.picture(gui=True)

    # -- the model ----------------------------------------------------------------------------
    def _spec(self) -> mujoco.MjSpec:
        scene, hand, phys = self.scene, self.hand, self.phys
        hand_cfg = hand.cfg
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
        opt.gravity = list(scene.gravity)
        unreachable = set(hand.unreachable)  # never tested against the object, as on PyBullet
        for geom in spec.geoms:
            reach = geom.parent.name not in unreachable
            geom.contype, geom.conaffinity = (HAND_BITS["contype"], HAND_BITS["conaffinity"]) if reach else (0, 0)
            geom.friction = [float(hand_cfg.friction), 0.0, 0.0]
            geom.solref, geom.solimp = list(phys.solref), list(phys.solimp)
        for joint in spec.joints:
            joint.solref_limit = list(phys.limit_solref)
        for body in spec.bodies[1:]:  # every hand body (the first is the world)
            body.gravcomp = 1.0 if scene.gravity_compensation else 0.0
        for finger, link in zip(FINGERS, hand.tip_links):
            spec.body(link).add_site(name=f"tip.{finger}")
        for dof, kp, kd in zip(hand.dofs, scene.kp.tolist(), scene.kd.tolist()):
            spec.add_actuator(name=dof.slot, trntype=mujoco.mjtTrn.mjTRN_JOINT, target=dof.joint,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0] * 9,
                              biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0, -kp, -kd] + [0] * 7)
        self._add_sensors(spec)
        for slave, master, ratio in hand.couplings:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=slave, name2=master,
                              data=[0.0, ratio] + [0.0] * 10, solref=list(phys.equality_solref),
                              solimp=list(phys.equality_solimp))
        for j in hand.held:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=j,
                              data=[hand.start[j]] + [0.0] * 11, solref=list(phys.equality_solref),
                              solimp=list(phys.equality_solimp))
        self._add_object(spec)
        return spec

    def _add_sensors(self, spec: mujoco.MjSpec) -> None:
        """What a trial records, as MuJoCo sensors in this order (their layout: `_index`): per DOF its
        angle, velocity and the law's torque (the actuator's force plus g(q), which `actgravcomp` routes
        through the DOF's joint), the hinge angle, both fingertips, the clock, the hinge's speed, and per
        finger link the contacts with the object (each contact's force in its frame, the normal first)."""
        S, O = mujoco.mjtSensor, mujoco.mjtObj
        joint = dict(objtype=O.mjOBJ_JOINT)
        for kind in (S.mjSENS_JOINTPOS, S.mjSENS_JOINTVEL, S.mjSENS_JOINTACTFRC):
            for dof in self.hand.dofs:
                spec.add_sensor(type=kind, objname=dof.joint, **joint)
        for dof in self.hand.dofs:
            spec.joint(dof.joint).actgravcomp = self.scene.gravity_compensation
        spec.add_sensor(type=S.mjSENS_JOINTPOS, objname="hinge", **joint)
        for finger in FINGERS:
            spec.add_sensor(type=S.mjSENS_FRAMEPOS, objtype=O.mjOBJ_SITE, objname=f"tip.{finger}")
        spec.add_sensor(type=S.mjSENS_CLOCK)
        spec.add_sensor(type=S.mjSENS_JOINTVEL, objname="hinge", **joint)
        force = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
        for finger in FINGERS:
            for link in self.hand.finger_links[finger]:
                spec.add_sensor(type=S.mjSENS_CONTACT, objtype=O.mjOBJ_BODY, objname=link, reftype=O.mjOBJ_BODY,
                                refname="object", intprm=[force, 0, CONTACTS_PER_LINK])

    def _add_object(self, spec: mujoco.MjSpec) -> None:
        obj, phys = self.scene.object, self.phys
        s, h = obj.size, obj.height
        body = spec.worldbody.add_body(name="object", pos=obj.position.tolist(), mass=obj.mass,
                                       inertia=obj.inertia.tolist(), ipos=[0, 0, 0], iquat=[1, 0, 0, 0],
                                       explicitinertial=True)
        body.add_joint(name="hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                       damping=obj.hinge_damping, frictionloss=obj.hinge_friction,
                       solref_friction=list(phys.hinge_friction_solref),
                       solimp_friction=list(phys.hinge_friction_solimp))
        kind, size = {"sphere": (mujoco.mjtGeom.mjGEOM_SPHERE, [s, 0, 0]),
                      "cylinder": (mujoco.mjtGeom.mjGEOM_CYLINDER, [s, h / 2, 0]),
                      "cube": (mujoco.mjtGeom.mjGEOM_BOX, [s / 2] * 3)}[obj.shape]
        # The higher priority makes a contact's friction the object's: PyBullet multiplies the two.
        body.add_geom(name="object", type=kind, size=size, priority=1, **OBJECT_BITS,
                      friction=[obj.friction * float(self.hand.cfg.friction), 0.0, 0.0],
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
        factor = self.scene.armature_factor - 1.0
        scaled = set(self.hand.armature_links)  # the links PyBullet's armature weighs
        for j in self.hand.movable:
            self.spec.joint(j).armature = factor * joint_axis_inertia(model, data, model.joint(j).id, scaled)
        return self.spec.compile()

    def _start_qpos(self, model) -> np.ndarray:
        hand = self.hand
        qpos = np.zeros(model.nq)
        for j in hand.movable:
            qpos[model.joint(j).qposadr[0]] = hand.start[j]
        for slave, master, ratio in hand.couplings:
            qpos[model.joint(slave).qposadr[0]] = ratio * hand.start[master]
        return qpos

    def _index(self) -> None:
        """Where the model keeps what a trial reads, and `step` bound to this model and its data."""
        m, hand = self.model, self.hand
        self._movable_qpos = np.array([m.joint(j).qposadr[0] for j in hand.movable])
        self._hinge_qpos = m.joint("hinge").qposadr[0]
        self._object_geom = m.geom("object").id
        self._readout, self._clock = self._sensor_columns(m)
        self._qpos0 = self._start_qpos(m)
        self.step = self._stepper()

    def _sensor_columns(self, m) -> tuple[Readout, int]:
        """Where each recorded quantity sits in `sensordata` (the order of `_add_sensors`), and the clock."""
        adr, dim = m.sensor_adr, m.sensor_dim
        span = lambda first, n: np.concatenate([np.arange(adr[i], adr[i] + dim[i]) for i in range(first, first + n)])
        first, forces = 17, {}
        for finger in FINGERS:
            n = len(self.hand.finger_links[finger])
            # Each contact's three force components, the normal first: the normals are every third.
            forces[finger] = span(first, n)[0::3] if n else np.zeros(0, dtype=int)
            first += n
        readout = Readout(width=int(m.nsensordata), q=span(0, 4), qd=span(4, 4), torque=span(8, 4), angle=int(span(12, 1)[0]),
                          tips=span(13, 2), omega=int(span(16, 1)[0]),
                          force_index=forces["index"], force_thumb=forces["thumb"])
        return readout, int(span(15, 1)[0])

    # -- state --------------------------------------------------------------------------------
    def reset(self, sensing: str = "full") -> Readout:
        """Back to the start state exactly (mj_resetData clears warm starts and contacts too). Every
        sensor is read whatever the sensing: it costs the same here."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self._qpos0
        mujoco.mj_forward(m, d)
        return self._readout

    def _check_placement(self) -> None:
        """The object clear of every hand geom at the start pose (reachable or not, as on PyBullet)."""
        m, d, obj = self.model, self.data, self._object_geom
        fromto = np.zeros(6)
        for g in range(m.ngeom):
            if g != obj and mujoco.mj_geomDistance(m, d, g, obj, 0.01, fromto) <= 0.0:
                raise self.scene.overlap_error()

    def object_angle(self) -> float:
        """The hinge angle, unwrapped (a MuJoCo hinge keeps counting past 2π)."""
        return float(self.data.qpos[self._hinge_qpos])

    def joint_angles(self) -> list[float]:
        return self.data.qpos[self._movable_qpos].tolist()

    # -- one control period -------------------------------------------------------------------
    def _stepper(self):
        """`step`: the actuators' targets set once per control period, then mj_step2 (finishing the
        sub-step begun at the last row), substeps − 1 whole mj_steps, and mj_step1 (the new state's
        positions, velocities and their sensors): the same arithmetic as mj_step, with the state's
        sensors read after it. The row is `sensordata` itself, copied once by the runner: all the
        Python there is per period (benchmarks/bench_engines.py). It holds the torques and contact
        forces of the period's last sub-step, as on PyBullet."""
        m, d, whole = self.model, self.data, self.substeps - 1
        step1, step2, step_n, ctrl, sensordata = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_step, d.ctrl, d.sensordata

        def step(q_des) -> np.ndarray:
            ctrl[:] = q_des
            step2(m, d)
            if whole:
                step_n(m, d, whole)
            step1(m, d)
            return sensordata
        return step

    def unsound(self, rows: np.ndarray, first: int = 0) -> tuple[np.ndarray, str]:
        """Where MuJoCo reset itself (it does when its accelerations are unusable: its clock starts again)."""
        expected = np.arange(first + 1, first + len(rows) + 1) * self.substeps * self.physics_dt
        reset = np.abs(rows[:, self._clock] - expected) > 0.5 * self.physics_dt
        return reset, "MuJoCo found its accelerations unusable (NaN or huge)"

    # -- pictures and closing -----------------------------------------------------------------
    def picture(self, gui: bool = False):
        """Drawn by PyBullet's renderer, in a PyBullet scene of the same Scene (never stepped: a free
        hinge, one sub-step), so that both engines' pictures compare."""
        if self._picture is None:
            try:
                from cpg_lab.sim.pybullet_engine import PyBulletEngine
            except ImportError as err:
                raise PictureUnavailable(f"physics=mujoco draws through PyBullet's renderer, which is not "
                                         f"installed ({err}): pip install pybullet") from None
            obj = dataclasses.replace(self.scene.object, hinge_friction=0.0, hinge_damping=0.0)
            self._picture_engine = PyBulletEngine(dataclasses.replace(self.scene, object=obj), 1, 1, gui)
            self._picture = self._picture_engine.picture()
        return self._picture

    def close(self) -> None:
        if self._picture_engine is not None:
            self._picture_engine.close()
