"""The physics against physics on both engines (docs/physics.md): each test runs on PyBullet and on
MuJoCo, held to the same bounds unless its docstring says why not. What differs is only how a test
reaches into an engine (a wall, a contact's force, a spun hinge), in the helpers below."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import HANDS, OBJECTS, ROOT, compose_config
from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.sim.engines import ENGINES, make_simulation
from cpg_lab.model.objects import object_mass_and_inertia

mujoco = pytest.importorskip("mujoco")

STEPS = 300
T = np.arange(STEPS) * 0.01
FAR = "hand.object_anchor=[0.0,1.0,0.0]"  # free space: the object a metre away


@pytest.fixture
def make():
    made = []

    def build(engine, *overrides):
        sim = make_simulation(compose_config([f"physics={engine}", *overrides]))
        made.append(sim)
        return sim
    yield build
    for sim in made:
        sim.close()


def sine(freq=1.0, slots=range(4)):
    out = np.zeros((STEPS, 4))
    for i in slots:
        out[:, i] = 0.5 - 0.5 * np.cos(2 * np.pi * freq * T)
    return out


# -- reaching into an engine ----------------------------------------------------------------------
def add_wall(sim, engine, half, centre) -> object:
    """A fixed box the hand touches, in the trial's start state; returns what identifies it."""
    if engine == "pybullet":
        c = sim.engine.client
        wall = c.createMultiBody(baseMass=0, baseCollisionShapeIndex=c.createCollisionShape(c.GEOM_BOX, halfExtents=half),
                                 basePosition=list(centre))
        sim.engine._start_state = c.saveState()
        return wall
    from cpg_lab.sim.mujoco_engine import OBJECT_BITS
    e = sim.engine
    body = e.spec.worldbody.add_body(name="wall", pos=list(centre))
    body.add_geom(name="wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half), **OBJECT_BITS)
    e.model = e.spec.compile()
    e.data = mujoco.MjData(e.model)
    e._index()
    e.reset()
    return e.model.geom("wall").id


def link_frame(sim, engine, link: str) -> np.ndarray:
    """The world position of a URDF link's frame in the simulation's current state."""
    if engine == "pybullet":
        return np.asarray(sim.engine.client.getLinkState(sim.engine.body, sim.engine.link_index[link])[4])
    return sim.engine.data.xpos[sim.engine.model.body(link).id].copy()


def joint_axis(sim, engine, joint: str) -> tuple[np.ndarray, np.ndarray]:
    """A joint's anchor and axis (world) in the current state."""
    if engine == "pybullet":
        c, h = sim.engine.client, sim.engine
        state = c.getLinkState(h.body, h.joint_index[joint])
        return np.asarray(state[4]), np.asarray(c.getMatrixFromQuaternion(state[5])).reshape(3, 3)[:, 0]
    jid = sim.engine.model.joint(joint).id
    return sim.engine.data.xanchor[jid].copy(), sim.engine.data.xaxis[jid].copy()


def contacts_with(sim, engine, wall) -> list[tuple[str, np.ndarray, np.ndarray, float]]:
    """(link, point, force on the hand, normal force) of every contact between the hand and `wall`."""
    out = []
    if engine == "pybullet":
        names = {j: n for n, j in sim.engine.link_index.items()}
        for pt in sim.engine.client.getContactPoints(bodyA=sim.engine.body, bodyB=wall):
            # Normal along the normal on B (the wall), which points towards A (the finger), plus friction.
            f = pt[9] * np.asarray(pt[7]) + pt[10] * np.asarray(pt[11]) + pt[12] * np.asarray(pt[13])
            out.append((names[pt[3]], np.asarray(pt[5]), f, pt[9]))
        return out
    m, d = sim.engine.model, sim.engine.data
    mujoco.mj_forward(m, d)  # the constraint forces of the state the trial ended in
    local = np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        if wall not in (con.geom1, con.geom2):
            continue
        mujoco.mj_contactForce(m, d, i, local)
        f = con.frame.reshape(3, 3).T @ local[:3]  # the force geom1 exerts on geom2, world frame
        hand_geom = con.geom2 if con.geom1 == wall else con.geom1
        on_hand = f if hand_geom == con.geom2 else -f
        out.append((m.body(m.geom_bodyid[hand_geom]).name, con.pos.copy(), on_hand, local[0]))
    return out


def hinge_alone(sim, engine, seconds: float, omega: float = 0.0, torque: float = 0.0) -> tuple[float, float]:
    """The hand at rest, the object started at `omega` and held under a constant `torque` about its
    hinge: (angle, angular velocity) `seconds` later."""
    sim.engine.reset()
    n = int(round(seconds / sim.physics_dt))
    if engine == "pybullet":
        c, obj = sim.engine.client, sim.engine.object_body
        c.resetJointState(obj, 0, 0.0, omega)
        for _ in range(n):
            if torque:
                c.applyExternalTorque(obj, 0, [0.0, 0.0, torque], c.WORLD_FRAME)
            c.stepSimulation()
        return sim.engine.object_angle(), c.getJointState(obj, 0)[1]
    m, d = sim.engine.model, sim.engine.data
    hinge = m.joint("hinge")
    d.qvel[hinge.dofadr[0]] = omega
    d.qfrc_applied[hinge.dofadr[0]] = torque
    mujoco.mj_step(m, d, n)
    return float(d.qpos[hinge.qposadr[0]]), float(d.qvel[hinge.dofadr[0]])


# -- tracking and contacts ------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_free_space_tracking_is_no_worse_than_the_gains_lag(make, engine, hand):
    """A 1 Hz sine over each DOF's range: RMS error (after the first period) ≤ 1.2 × what a
    first-order lag of Kd/Kp implies, A ωτ/√(1+ω²τ²)/√2 (tests/test_physics.py's bound)."""
    sim = make(engine, f"hand={hand}", FAR)
    rec = sim.run_trial(sim.hand.out_to_q_des(sine()))
    rms = np.sqrt(np.mean(np.degrees(rec.q - rec.q_des)[100:] ** 2, axis=0))
    w = 2 * np.pi
    for i, dof in enumerate(sim.hand.dofs):
        tau = dof.kd / dof.kp
        bound = math.degrees(dof.q_max - dof.q_min) / 2 * w * tau / math.sqrt(1 + (w * tau) ** 2) / math.sqrt(2)
        print(f"{engine} {hand} {dof.slot}: RMS {rms[i]:.2f}° (lag bound {bound:.2f}°)")
        assert rms[i] <= 1.2 * bound, f"{engine} {hand} {dof.slot}: RMS {rms[i]:.2f}° > 1.2 × {bound:.2f}°"


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_blocked_finger_pushes_with_the_laws_torque(make, engine, hand):
    """The index flexes against a fixed box: at rest, the generalized force of the contacts on the
    coupled PIP–DIP (moment about the PIP axis + ratio × moment about the DIP axis, by virtual work)
    balances the law's Kp (q_des − q) (g(q) cancels the links' weight)."""
    sim = make(engine, f"hand={hand}", FAR)
    sim.engine.reset()
    r = float(sim.hand.cfg.scale) * (0.006 if hand == "icub" else 0.010)
    half = [0.02, 0.005, 0.005]
    wall = add_wall(sim, engine, half, link_frame(sim, engine, "index_medial") + [0, 0, r + 0.003 + half[2]])
    out = np.zeros((STEPS, 4))
    out[:, 0] = 1.0
    rec = sim.run_trial(sim.hand.out_to_q_des(out))
    q, q_des = rec.q[-1, 0], rec.q_des[-1, 0]
    assert q_des - q > math.radians(30), "the wall did not block the finger"
    ratio = {c.joint: c.ratio for c in sim.hand.cfg.couplings}.get("index_dip", 0.0)
    moment, force = 0.0, 0.0
    for joint, weight, links in (("index_pip", 1.0, ("index_medial", "index_distal")),
                                 ("index_dip", ratio, ("index_distal",))):
        anchor, axis = joint_axis(sim, engine, joint)
        for link, point, f, normal in contacts_with(sim, engine, wall):
            if link in links:
                moment += weight * float(np.dot(np.cross(point - anchor, f), axis))
    force = sum(n for *_, n in contacts_with(sim, engine, wall))
    law = rec.torque[-1, 0]
    kp_e = sim.scene.kp[0] * (q_des - q)
    print(f"{engine} {hand}: law torque {law:.4f} N·m, Kp·e {kp_e:.4f}, contact moment {moment:.4f} N·m, "
          f"contact force {force:.2f} N")
    assert abs(law - kp_e) < 0.15 * abs(law)  # g(q) and q̇ are small at rest
    assert moment == pytest.approx(-kp_e, rel=0.02)
    assert 1.0 < force < 100.0, f"contact force {force:.1f} N is not a finger's"


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_random_trajectories_stay_stable_and_in_range(make, engine, hand):
    """Uniform random targets every 10 ms on all nine objects: finite, and no DOF > 3° past its range."""
    rng = np.random.default_rng(1)
    worst = 0.0
    for obj in OBJECTS:
        sim = make(engine, f"hand={hand}", f"object={obj}")
        h = sim.hand
        rec = sim.run_trial(h.out_to_q_des(rng.random((STEPS, 4))), record_joints=True)
        assert np.all(np.isfinite(rec.q)) and np.all(np.isfinite(rec.object_angle))
        worst = max(worst, np.maximum(h.q_min - rec.q, rec.q - h.q_max).max())
        for name, angles in rec.extra["joints"].items():
            assert np.all(np.isfinite(angles)), name
    assert math.degrees(worst) < 3.0, f"{engine} {hand}: a DOF went {math.degrees(worst):.1f}° past its range"


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_index_sweep_turns_the_object_and_fingers_away_do_not(make, engine, hand):
    sim = make(engine, f"hand={hand}", "object=sphere_medium")
    sweep = np.zeros((STEPS, 4))
    sweep[:, 0] = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * T)
    sweep[:, 1] = 0.5 + 0.5 * np.sin(2 * np.pi * 2 * T)
    turned = sim.run_trial(sim.hand.out_to_q_des(sweep))
    still = sim.run_trial(sim.hand.out_to_q_des(np.zeros((STEPS, 4))))
    print(f"{engine} {hand}: sweep turns {turned.rotation:.2f} rad ({1 - turned.contact_fractions()['contact.none']:.0%}"
          f" of steps in contact, peak {turned.force_index.max():.1f} N), still {still.rotation:.2e}")
    assert abs(turned.rotation) > 1.0
    assert 1.0 < turned.force_index.max() < 200.0
    assert still.rotation == 0.0 and not still.contact.any()


# -- couplings, held joints, determinism ------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_coupled_joints_follow_their_driver(make, engine, hand):
    """A 2 Hz sine with the small sphere in the way: every coupled joint within 1° of ratio × driver."""
    sim = make(engine, f"hand={hand}", "object=sphere_small")
    rec = sim.run_trial(sim.hand.out_to_q_des(sine(freq=2.0)), record_joints=True)
    joints = rec.extra["joints"]
    assert sim.hand.cfg.couplings and rec.contact.any()
    for c in sim.hand.cfg.couplings:
        gap = np.degrees(np.abs(joints[c.joint] - c.ratio * joints[c.master])).max()
        print(f"{engine} {hand} {c.joint} follows {c.master} within {gap:.3f}°")
        assert gap < 1.0


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_held_joints_stay_at_their_start_angles(make, engine, hand):
    """Random targets with an object in the way: every joint that is neither a DOF nor coupled, held
    (hand.held_as: motor, not frozen into the model), stays within 1° of its start angle (a fixed
    opposition at hand.thumb.fixed_opposition_deg)."""
    sim = make(engine, f"hand={hand}", "object=cube_medium", "hand.held_as=motor")
    rec = sim.run_trial(sim.hand.out_to_q_des(np.random.default_rng(2).random((STEPS, 4))), record_joints=True)
    assert sim.hand.held
    for j in sim.hand.held:
        drift = np.degrees(np.abs(rec.extra["joints"][j] - sim.hand.start[j])).max()
        print(f"{engine} {hand} {j} held within {drift:.3f}°")
        assert drift < 1.0, f"{engine} {hand}: held joint {j} moved {drift:.2f}°"


@pytest.mark.parametrize("engine", ENGINES)
def test_fixed_opposition_holds_the_thumb_and_frees_its_abduction(make, engine):
    sim = make(engine, FAR, "hand.thumb.opposition=fixed", "hand.thumb.fixed_opposition_deg=40", "hand.held_as=motor")
    assert sim.hand.dofs[3].name == "AA_T"
    rec = sim.run_trial(sim.hand.out_to_q_des(sine()), record_joints=True)
    assert np.abs(np.degrees(rec.extra["joints"]["thumb_opposition"]) - 40).max() < 1.0
    assert np.ptp(np.degrees(rec.extra["joints"]["thumb_aa"])) > 20


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_same_trajectory_gives_bit_identical_records(make, engine, hand):
    sim = make(engine, f"hand={hand}", "object=cube_small")
    a = sine(freq=2.0)
    a[:, 1] = 0.5 + 0.5 * np.sin(2 * np.pi * 2 * T)
    q_a = sim.hand.out_to_q_des(a)
    first = sim.run_trial(q_a)
    again = sim.run_trial(q_a)
    sim.run_trial(sim.hand.out_to_q_des(np.random.default_rng(0).random((STEPS, 4))))
    after_other = sim.run_trial(q_a)
    fresh = make(engine, f"hand={hand}", "object=cube_small").run_trial(q_a)
    assert first.contact.any()  # the trajectory touches the object, so contacts are exercised
    for other in (again, after_other, fresh):
        for name, col in first.columns().items():
            assert np.array_equal(col, other.columns()[name]), name


@pytest.mark.slow
def test_engines_agree_on_what_a_trial_does(make):
    """Not a bound on one engine: the same sweep on both turns the object the same way, by a similar
    amount, with the index in contact for a similar share of the trial (docs/physics.md, "MuJoCo") — on the
    free hinge: under 0.01 N·m of hinge friction the engines part (the iCub's sweep turns 1.55 rad on
    PyBullet, 4.14 on MuJoCo), which is why each engine's hinge is calibrated by the same protocol
    (docs/calibration.md, "MuJoCo")."""
    sweep = np.zeros((STEPS, 4))
    sweep[:, 0] = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * T)
    sweep[:, 1] = 0.5 + 0.5 * np.sin(2 * np.pi * 2 * T)
    for hand in HANDS:
        recs = {e: (s := make(e, f"hand={hand}", "object=sphere_medium", "object.hinge_friction=0")).run_trial(
            s.hand.out_to_q_des(sweep))
                for e in ENGINES}
        rot = {e: r.rotation for e, r in recs.items()}
        share = {e: 1 - r.contact_fractions()["contact.none"] for e, r in recs.items()}
        print(f"{hand}: rotation {rot}, contact share {share}")
        assert np.sign(rot["pybullet"]) == np.sign(rot["mujoco"])
        assert 0.4 < rot["mujoco"] / rot["pybullet"] < 2.5
        assert abs(share["mujoco"] - share["pybullet"]) < 0.15


# -- the hinge --------------------------------------------------------------------------------------
def hinge_inertia(sim) -> float:
    return float(object_mass_and_inertia(sim.cfg.object)[1][2])


@pytest.mark.parametrize("engine", ENGINES)
def test_a_free_hinge_keeps_spinning_past_two_pi(make, engine):
    sim = make(engine, FAR, "object.hinge_friction=0")
    angle, velocity = hinge_alone(sim, engine, 3.0, omega=5.0)
    assert velocity == pytest.approx(5.0, rel=1e-3)
    assert angle == pytest.approx(15.0, rel=1e-2)  # unwrapped: 15 rad, not 15 − 2·2π


@pytest.mark.parametrize("engine", ENGINES)
def test_a_damped_hinge_decays_exponentially(make, engine):
    """object.hinge_damping b (N·m·s/rad): ω(t) = ω0 exp(−b t / I), angle ω0 I/b (1 − exp(−b t / I))."""
    b = 1.0e-5
    sim = make(engine, FAR, "object.hinge_friction=0", f"object.hinge_damping={b}")
    inertia = hinge_inertia(sim)
    angle, velocity = hinge_alone(sim, engine, 2.0, omega=5.0)
    decay = math.exp(-b * 2.0 / inertia)
    print(f"{engine}: ω {velocity:.4f} rad/s (law {5 * decay:.4f}), angle {angle:.4f} rad "
          f"(law {5 * inertia / b * (1 - decay):.4f})")
    assert velocity == pytest.approx(5.0 * decay, rel=0.01)
    assert angle == pytest.approx(5.0 * inertia / b * (1 - decay), rel=0.01)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_hinge_with_coulomb_friction_decelerates_uniformly_then_stops(make, engine):
    """object.hinge_friction τ (N·m): ω(t) = ω0 − τ t / I until it stops at ω0 I / τ, then stays still."""
    tau = 2.0e-5
    sim = make(engine, FAR, f"object.hinge_friction={tau}")
    inertia = hinge_inertia(sim)
    _, velocity = hinge_alone(sim, engine, 1.0, omega=5.0)
    print(f"{engine}: ω(1 s) {velocity:.4f} rad/s (law {5 - tau / inertia:.4f}), stops at {5 * inertia / tau:.2f} s")
    assert velocity == pytest.approx(5.0 - tau * 1.0 / inertia, rel=0.02)
    stop = 5.0 * inertia / tau
    angle_late, velocity_late = hinge_alone(sim, engine, stop + 0.5, omega=5.0)
    assert abs(velocity_late) < 0.02
    assert angle_late == pytest.approx(5.0 * stop / 2, rel=0.02)  # the area under ω(t)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("obj", OBJECTS)
def test_a_hinge_with_coulomb_friction_holds_below_its_bound(make, engine, hand, obj):
    """Coulomb's law at rest (docs/physics.md, "MuJoCo", the criterion): under object.hinge_friction 0.01
    N·m, a torque of half of it turns the object by less than 0.01 rad in a trial's 3 s and leaves |ω|
    under 0.01 rad / 3 s at its end, at the hand's physics step; twice the bound turns it (the push
    reaches the hinge)."""
    sim = make(engine, FAR, f"hand={hand}", f"object={obj}", "object.hinge_friction=0.01")
    held, omega = hinge_alone(sim, engine, 3.0, torque=0.005)
    pushed, _ = hinge_alone(sim, engine, 0.1, torque=0.02)
    print(f"{engine} {hand} {obj}: {held:.2e} rad and {omega:.2e} rad/s after 3 s under half the bound, "
          f"{pushed:.2f} rad in 0.1 s under twice it")
    assert pushed > 0.1
    assert abs(held) < 0.01 and abs(omega) < 0.01 / 3.0


def test_mujoco_hardens_the_hinges_friction_row_alone(make):
    """physics.mujoco.hinge_friction_solref/solimp reach the hinge's dof and no other: the hand's joints keep
    MuJoCo's default friction parameters, the contacts physics.mujoco.solref/solimp."""
    sim = make("mujoco", FAR)
    m, phys = sim.engine.model, sim.cfg.physics.mujoco
    hinge = m.joint("hinge").dofadr[0]
    np.testing.assert_array_equal(m.dof_solref[hinge], phys.hinge_friction_solref)
    np.testing.assert_array_equal(m.dof_solimp[hinge], phys.hinge_friction_solimp)
    default = mujoco.MjSpec().worldbody.add_body().add_joint()
    others = [d for d in range(m.nv) if d != hinge]
    np.testing.assert_array_equal(m.dof_solref[others], [default.solref_friction] * len(others))
    np.testing.assert_array_equal(m.dof_solimp[others], [default.solimp_friction] * len(others))
    np.testing.assert_array_equal(m.geom_solimp, [phys.solimp] * m.ngeom)


# -- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize("overrides, needle", [
    (["physics=pybullet", "physics.mujoco.cone=elliptic"], "physics.mujoco holds mujoco's settings"),
    (["physics=mujoco", "physics.pybullet.substeps.icub=4"], "physics.pybullet holds pybullet's settings"),
    (["physics=pybullet", "physics.mujoco.iterations=20"], "physics.mujoco holds mujoco's settings"),
    (["physics=mujoco", "physics.engine=bullet"], "physics.engine='bullet': use one of pybullet, mujoco"),
    (["physics=mujoco", "physics.mujoco.timestep.icub=0.003"], "physics.mujoco.timestep.icub=0.003: must be > 0 and divide"),
    (["physics=mujoco", "hand.name=tiny"], "physics.mujoco.timestep.tiny is not set"),
    (["physics=mujoco", "physics.mujoco.integrator=leapfrog"], "physics.mujoco.integrator='leapfrog': use one of"),
    (["physics=mujoco", "physics.mujoco.solimp=???"], "physics.mujoco.solimp is not set"),
    (["physics=mujoco", "object.size=-1"], "object.size=-1"),
    (["physics=mujoco", "hand.dofs.AA_I.joint=index_nope"], "hand.dofs.AA_I.joint: joint 'index_nope' is not in"),
    (["physics=mujoco", "hand.object_anchor=[-0.008,0.05,0.0]"], "overlaps"),
])
def test_bad_physics_config_is_one_line_naming_the_key(overrides, needle):
    with pytest.raises(ConfigError) as err:
        make_simulation(compose_config(overrides))
    assert needle in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_a_step_at_which_mujoco_blows_up_is_detected(make, tmp_path, monkeypatch):
    """Named in one line; MuJoCo's own warning leaves no MUJOCO_LOG.TXT in the working directory."""
    monkeypatch.chdir(tmp_path)
    sim = make("mujoco", FAR, "physics.mujoco.timestep.icub=0.01", "physics.mujoco.integrator=euler", "controller.armature_factor=1",
               "controller.gain_scale=1.0")
    with pytest.raises(PhysicsDiverged, match=r"lower physics\.mujoco\.timestep\.icub \(now 0\.01 s\)"):
        sim.run_trial(sim.hand.out_to_q_des(sine()))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


# -- the paper grid on MuJoCo ----------------------------------------------------------------------
def with_hydra(overrides):
    from hydra import compose, initialize_config_dir
    from cpg_lab.config.compose import CONF
    from cpg_lab.config.schema import register_configs
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=True)


@pytest.mark.parametrize("experiment, hand", [("paper_icub", "icub"), ("paper_dlr", "dlr"),
                                              ("opposition_vs_size", "icub")])
def test_the_mujoco_experiments_are_pybullets_on_mujoco_in_their_own_folders(experiment, hand):
    """<experiment>_mujoco (the paper grid per hand, the size × opposition factorial): every value of
    <experiment> with physics=mujoco (its calibrated hinge and unit among them), the same sweep, under
    its own experiment name: outputs/multirun/<experiment>_mujoco."""
    from omegaconf import OmegaConf
    grid = with_hydra([f"+experiment={experiment}_mujoco"])
    same = with_hydra([f"+experiment={experiment}", "physics=mujoco"])
    assert grid.hydra.sweeper.params == same.hydra.sweeper.params
    assert grid.experiment_name == f"{experiment}_mujoco" and same.experiment_name == experiment
    job = {k: v for k, v in OmegaConf.to_container(grid).items() if k not in ("hydra", "experiment_name")}
    assert job == {k: v for k, v in OmegaConf.to_container(same).items() if k not in ("hydra", "experiment_name")}
    assert grid.physics.engine == "mujoco" and grid.hand.name == hand and grid.trials == 5000
    assert grid.hydra.sweep.dir.endswith(f"outputs/multirun/{experiment}_mujoco")


def test_one_command_starts_the_mujoco_grid(tmp_path):
    """PHYSICS=mujoco scripts/paper_grid.sh, with a stand-in for Python that writes down what it is asked
    to run: the MuJoCo experiments, their own output and reference folders; an unknown engine, one line."""
    log, stub = tmp_path / "calls", tmp_path / "python"
    stub.write_text(f'#!/bin/sh\necho "$@" >> {log}\n')
    stub.chmod(0o755)
    env = {**os.environ, "PHYSICS": "mujoco", "SEEDS": "0", "PYTHON": str(stub),
           "OUTPUT_DIR": str(tmp_path / "outputs")}
    res = subprocess.run(["bash", str(ROOT / "scripts" / "paper_grid.sh")], env=env, capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0, res.stderr
    calls = log.read_text().splitlines()
    runs = [c for c in calls if c.startswith("run.py")]
    assert [r.split()[1] for r in runs] == ["+experiment=paper_dlr_mujoco", "+experiment=paper_icub_mujoco"]
    assert all("-m seed=0" in r for r in runs)
    # the committed MuJoCo copies (once there are any) are restored into this output folder first, then
    # each sweep's copied there
    restores = [c for c in calls if c.startswith("-m analysis.downsample --restore")]
    committed = (ROOT / "results" / "paper_grid_mujoco").is_dir()
    assert restores == [f"-m analysis.downsample --restore results/paper_grid_mujoco --to {tmp_path}/outputs/multirun"
                        ][:int(committed)]
    copies = [c for c in calls if c.startswith("-m analysis.downsample") and c not in restores]
    assert len(copies) == 2 and all(c.endswith("--to results/paper_grid_mujoco --every 50") for c in copies)
    assert not any("multirun/paper_dlr " in c or "multirun/paper_icub " in c for c in calls)
    bad = subprocess.run(["bash", str(ROOT / "scripts" / "paper_grid.sh")], env={**env, "PHYSICS": "bullet"},
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "PHYSICS=bullet" in bad.stderr
    assert log.read_text().splitlines() == calls  # nothing ran


# -- the real app -----------------------------------------------------------------------------------
def run_py(args, cwd):
    return subprocess.run([sys.executable, str(ROOT / "run.py"), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.slow
def test_bad_engine_through_the_app_is_one_line(tmp_path):
    res = run_py(["physics=bullet"], tmp_path)
    assert res.returncode != 0 and "Could not find 'physics/bullet'" in res.stderr
    assert "mujoco" in res.stderr and "pybullet" in res.stderr and "Traceback" not in res.stderr
    res = run_py(["physics=mujoco", "physics.pybullet.substeps.icub=6", "trials=2"], tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.strip().splitlines()[-1].startswith("error: physics.pybullet holds pybullet's settings")
    assert not (tmp_path / "outputs" / "runs" / "default").exists() or not list(
        (tmp_path / "outputs").rglob("trials.parquet"))


@pytest.mark.slow
@pytest.mark.parametrize("hand", HANDS)
def test_a_mujoco_run_through_the_app_leaves_a_folder_the_analysis_draws(tmp_path, hand):
    res = run_py(["physics=mujoco", f"hand={hand}", "trials=20", "progress=none"], tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    [folder] = [p.parent for p in (tmp_path / "outputs" / "runs").rglob("result.json")]
    from cpg_lab.app.outputs import CHECKPOINT
    for name in ("result.json", "trials.parquet", CHECKPOINT, "run.log", ".hydra/config.yaml",
                 "run_config/identity.yaml", "rollouts/trial_000000.parquet", "rollouts/trial_000019.parquet"):
        assert (folder / name).is_file(), name
    assert "engine: mujoco" in (folder / "run_config" / "identity.yaml").read_text()
    import pandas as pd
    trials = pd.read_parquet(folder / "trials.parquet")
    assert len(trials) == 20 and trials["reward"].notna().all()
    rollout = pd.read_parquet(folder / "rollouts" / "trial_000019.parquet")
    assert len(rollout) == STEPS and {"q.FE_I", "torque.ROT_T", "force.index", "object_angle"} <= set(rollout)
    out = tmp_path / "figures"
    drawn = subprocess.run([sys.executable, "-m", "analysis", str(folder), "--out", str(out)],
                           cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert drawn.returncode == 0, drawn.stderr[-3000:]
    assert len(list(out.rglob("*.png"))) >= 3


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("hand", HANDS)
def test_recorded_contact_force_is_the_sum_of_the_contacts_normal_forces(make, engine, hand):
    """The index pressed on a hinge held by Coulomb friction: force.index of the record's last row is the sum of
    the normal forces of the index's contacts with the object, read from the engine anew. MuJoCo's row
    holds the forces of the step's last sub-step and the engine is read at the state after it, so there
    the object must be at rest for the two to be comparable."""
    sim = make(engine, f"hand={hand}", "object=cylinder_large", "object.hinge_friction=1.0")
    out = np.zeros((STEPS, 4))
    out[:, 0] = 1.0
    rec = sim.run_trial(sim.hand.out_to_q_des(out))
    target = sim.engine.object_body if engine == "pybullet" else sim.engine.model.geom("object").id
    index = set(sim.hand.cfg.finger_links["index"])
    normal = sum(n for link, _, _, n in contacts_with(sim, engine, target) if link in index)
    print(f"{engine} {hand}: recorded {rec.force_index[-1]:.3f} N, contacts {normal:.3f} N, "
          f"object turned {rec.object_angle[-1] - rec.object_angle[-50]:.2e} rad in the last 0.5 s")
    assert rec.contact[-1] in (1, 3)
    if engine == "mujoco":
        assert abs(rec.object_angle[-1] - rec.object_angle[-50]) < 1e-3  # at rest: the hinge holds the push
    assert rec.force_index[-1] == pytest.approx(normal, rel=0.02)


@pytest.mark.slow
def test_the_engine_benchmark_runs(tmp_path):
    """benchmarks/bench_engines.py on its smallest workload (its timings are read by hand, not asserted)."""
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_engines.py"), "--trials", "1",
                          "--rounds", "1"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = [line.split() for line in res.stdout.splitlines() if line.split()[:1] in (["icub"], ["dlr"])]
    assert sorted((r[0], r[1]) for r in rows) == sorted((h, e) for h in HANDS for e in ENGINES)
