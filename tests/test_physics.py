"""PyBullet-specific physics: the model it loads (frozen joints, capsules, the contact filter, no gravity),
the URDFs, learning sensing, bad input. The laws both engines must obey are in tests/test_engines.py."""
from __future__ import annotations

import math
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import HANDS, OBJECTS, ROOT
from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.diverged import PhysicsDiverged
from cpg_lab.model.hand import DOF_SLOTS

STEPS = 300
T = np.arange(STEPS) * 0.01
FAR = "hand.object_anchor=[0.0,1.0,0.0]"  # free space: the object a metre away


def sine(freq=1.0, slots=range(4), phase=0.0):
    out = np.zeros((STEPS, 4))
    for i in slots:
        out[:, i] = 0.5 - 0.5 * np.cos(2 * np.pi * freq * T + phase)
    return out


def test_hand_scale_scales_the_fingers(make_sim):
    base = make_sim(FAR)
    big = make_sim(FAR, "hand.scale=2.0")
    for sim in (base, big):
        sim.engine.reset()
    tip = lambda s: np.asarray(s.engine.client.getLinkState(s.engine.body, s.engine.tip_links[0])[4])
    root = lambda s: np.asarray(s.engine.client.getLinkState(s.engine.body, s.engine.link_index["index_proximal"])[4])
    assert np.linalg.norm(tip(big) - root(big)) == pytest.approx(2 * np.linalg.norm(tip(base) - root(base)), rel=1e-6)
    m = lambda s: s.engine.client.getDynamicsInfo(s.engine.body, s.engine.link_index["index_medial"])[0]
    assert m(big) == pytest.approx(8 * m(base), rel=1e-6)


@pytest.mark.parametrize("held_as", ["motor", "fixed"])
def test_fixed_opposition_holds_the_thumb_and_frees_its_abduction(make_sim, held_as):
    sim = make_sim(FAR, "hand.thumb.opposition=fixed", "hand.thumb.fixed_opposition_deg=40", f"hand.held_as={held_as}")
    assert sim.hand.dofs[3].name == "AA_T"
    rec = sim.run_trial(sim.hand.out_to_q_des(sine()), record_joints=True)
    assert np.ptp(np.degrees(rec.extra["joints"]["thumb_aa"])) > 20  # abduction now swings
    if held_as == "motor":
        assert np.abs(np.degrees(rec.extra["joints"]["thumb_opposition"]) - 40).max() < 1.0
    else:  # frozen at 40°: not a joint PyBullet steps (where the thumb then sits: the next test)
        assert "thumb_opposition" not in rec.extra["joints"]


def link_poses(sim) -> dict[str, np.ndarray]:
    """Every link's world position and orientation (quaternion, sign fixed) at the start pose."""
    sim.engine.reset()
    c, body = sim.engine.client, sim.engine.body
    poses = {}
    for name, link in sim.engine.link_index.items():
        state = c.getLinkState(body, link, computeForwardKinematics=1)
        quat = np.asarray(state[5])
        poses[name] = np.concatenate([state[4], quat if quat[3] >= 0 else -quat])
    return poses


@pytest.mark.parametrize("hand, extra", [("icub", ()), ("dlr", ()),
                                         ("icub", ("hand.thumb.opposition=fixed", "hand.thumb.fixed_opposition_deg=40"))])
def test_a_held_joint_is_frozen_where_the_motor_held_it(make_sim, hand, extra):
    """hand.held_as=fixed: every held joint is a fixed joint of the loaded model (PyBullet does not step
    it), and every link sits where the motor-held model puts it at the start."""
    frozen = make_sim(f"hand={hand}", FAR, "hand.held_as=fixed", *extra)
    motor = make_sim(f"hand={hand}", FAR, "hand.held_as=motor", *extra)
    h, f, m = frozen.hand, frozen.engine, motor.engine
    assert h.held_names and not h.held
    for name in h.held_names:
        assert f.client.getJointInfo(f.body, f.joint_index[name])[2] == f.client.JOINT_FIXED, name
        assert m.client.getJointInfo(m.body, m.joint_index[name])[2] != m.client.JOINT_FIXED
    assert len(h.movable) == len(motor.hand.movable) - len(h.held_names)
    a, b = link_poses(frozen), link_poses(motor)
    worst = max(np.abs(a[n] - b[n]).max() for n in a)
    assert worst < 1e-6, f"a frozen link is {worst:.2e} away from where the motor held it"
    # The armature weighs the same links either way: the mass distribution is unchanged.
    for name, link in f.link_index.items():
        assert f.client.getDynamicsInfo(f.body, link)[2] == m.client.getDynamicsInfo(
            m.body, m.link_index[name])[2], name


@pytest.mark.parametrize("hand", HANDS)
def test_no_gravity_tracks_as_compensated_gravity(make_sim, hand):
    """Eq 13's g(q) cancels gravity on the fixed hand: without gravity (the default) the free-space
    trajectory is that of the gravity-loaded, compensated hand, to well within the tracking test's bound."""
    q = {}
    for name, extra in (("none", ()), ("loaded", ("controller.gravity=[0,0,-9.81]", "controller.gravity_compensation=true"))):
        sim = make_sim(f"hand={hand}", FAR, *extra)
        q[name] = sim.run_trial(sim.hand.out_to_q_des(sine())).q
    gap = np.degrees(np.abs(q["none"] - q["loaded"])).max()
    print(f"{hand}: no gravity vs compensated gravity, largest gap {gap:.4f}°")
    assert gap < 0.1


def test_gravity_exerts_no_moment_about_the_hinge(make_sim):
    """The hinge is the world's z axis: under gravity a spun object on a free hinge keeps its speed."""
    for extra in ((), ("controller.gravity=[0,0,-9.81]",)):
        sim = make_sim(FAR, "object=cube_large", "object.hinge_friction=0", *extra)
        e = sim.engine
        e.reset()
        e.client.resetJointState(e.object_body, 0, 0.0, 3.0)
        for _ in range(100 * sim.substeps):
            e.client.stepSimulation()
        assert e.client.getJointState(e.object_body, 0)[1] == pytest.approx(3.0, rel=1e-6)


@pytest.mark.parametrize("hand", HANDS)
def test_capsules_are_the_finger_links_surface(make_sim, hand):
    """hand.collision_shape=capsule: each finger link has one capsule where it had a cylinder and a
    sphere, and its surface lies at the finger's radius: a probe beside the middle of a phalanx and one
    beyond the fingertip are exactly as far as geometry says. (PyBullet loads a URDF cylinder as the
    convex hull of a faceted one, GEOM_MESH, with a 1 mm collision margin: 1 mm too close.)"""
    caps = make_sim(f"hand={hand}", FAR, "hand.collision_shape=capsule")
    chain = make_sim(f"hand={hand}", FAR, "hand.collision_shape=cylinder_sphere")
    radius = 0.006 if hand == "icub" else 0.010
    probe_r, clear = 0.004, 0.01
    for sim in (caps, chain):
        c, h = sim.engine.client, sim.engine
        medial, distal, tip = h.link_index["index_medial"], h.link_index["index_distal"], h.tip_links[0]
        shapes = sorted(d[2] for d in c.getCollisionShapeData(h.body, medial))
        assert shapes == ([c.GEOM_CAPSULE] if sim is caps else sorted([c.GEOM_SPHERE, c.GEOM_MESH])), shapes
        h.reset()
        frame = lambda link: c.getLinkState(h.body, link, computeForwardKinematics=1)
        mid = (np.asarray(frame(medial)[4]) + np.asarray(frame(distal)[4])) / 2  # the medial phalanx's middle
        rot = np.asarray(c.getMatrixFromQuaternion(frame(medial)[5])).reshape(3, 3)  # its axis is local y
        probe = c.createMultiBody(0, c.createCollisionShape(c.GEOM_SPHERE, radius=probe_r))
        for link, centre, direction, cylinder_side in ((medial, mid, rot[:, 2], True),
                                                       (distal, np.asarray(frame(tip)[4]), rot[:, 1], False)):
            c.resetBasePositionAndOrientation(probe, (centre + direction * (radius + clear + probe_r)).tolist(), [0, 0, 0, 1])
            gap = min(pt[8] for pt in c.getClosestPoints(h.body, probe, 0.1, link))
            margin = 0.001 if sim is chain and cylinder_side else 0.0
            assert gap == pytest.approx(clear - margin, abs=2e-5), (sim.cfg.hand.collision_shape, link, gap)


@pytest.mark.parametrize("hand", HANDS)
def test_learning_sensing_gives_the_rollouts_reward_and_contacts(make_sim, hand):
    """A learning trial reads less (no fingertips, the angle at the end only) but runs the same physics."""
    sim = make_sim(f"hand={hand}", "object=sphere_medium")
    sweep = sine(freq=2.0)
    sweep[:, 1] = 0.5 + 0.5 * np.sin(2 * np.pi * 2 * T)
    q_des = sim.hand.out_to_q_des(sweep)
    full, light = sim.run_trial(q_des), sim.run_trial(q_des, sensing="learning")
    assert abs(full.rotation) > 0.1 and full.contact.any()
    assert light.rotation == full.rotation and sim.reward(light) == sim.reward(full)
    for name in ("q", "torque", "contact", "force_index", "force_thumb"):
        assert np.array_equal(getattr(light, name), getattr(full, name)), name
    assert light.contact_fractions() == full.contact_fractions()
    with pytest.raises(ValueError, match="sensing='full'"):
        light.columns()


@pytest.mark.slow
def test_the_unreachable_links_never_touch_the_object(make_sim):
    """The filtered pairs are ones that cannot touch: with the filter off, random trials on every object
    never bring the palm or the middle finger into contact."""
    for obj in ("sphere_large", "cube_large", "cylinder_small"):
        sim = make_sim(f"object={obj}", "hand.unreachable_links=[]")
        never = {sim.engine.link_id(n) for n in compose_unreachable()}
        rng = np.random.default_rng(3)
        for _ in range(2):
            sim.run_trial(sim.hand.out_to_q_des(rng.random((STEPS, 4))))
            for pt in sim.engine.client.getContactPoints(bodyA=sim.engine.body, bodyB=sim.engine.object_body):
                assert pt[3] not in never


def compose_unreachable() -> list[str]:
    from conftest import compose_config
    return list(compose_config([]).hand.unreachable_links)


# -- the URDFs ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["icub_hand", "dlr_hit_hand2"])
def test_urdf_passes_check_urdf(name):
    if shutil.which("check_urdf") is None:
        pytest.skip("check_urdf not installed (Debian liburdfdom-tools; .ci/run installs it)")
    res = subprocess.run(["check_urdf", str(ROOT / "urdf" / f"{name}.urdf")], capture_output=True, text=True)
    assert res.returncode == 0 and "Successfully Parsed XML" in res.stdout, res.stdout + res.stderr


def test_urdfs_load_without_warnings():
    code = ("import pybullet as p; c=p.connect(p.DIRECT)\n"
            "for f in ['icub_hand','dlr_hit_hand2']: p.loadURDF(f'urdf/{f}.urdf', useFixedBase=True, "
            "flags=p.URDF_USE_INERTIA_FROM_FILE)\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0
    text = (res.stdout + res.stderr).lower()
    assert "warning" not in text and "error" not in text, text


def test_committed_urdfs_are_what_the_generator_writes():
    sys.path.insert(0, str(ROOT / "urdf"))
    import generate
    for name, spec in generate.HANDS.items():
        assert (ROOT / "urdf" / f"{name}.urdf").read_text() == generate.hand_urdf(name, spec), name


# -- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize("override, needle", [
    ("object.size=-1", "object.size=-1"),
    ("object.size=0", "object.size=0"),
    ("hand.dofs.FE_I.range_deg=[90,0]", "hand.dofs.FE_I.range_deg"),
    ("hand.dofs.AA_I.joint=index_nope", "hand.dofs.AA_I.joint: joint 'index_nope' is not in"),
    ("hand.urdf=urdf/missing.urdf", "hand.urdf: no file at"),
    ("hand.scale=-2", "hand.scale=-2"),
    ("hand.thumb.opposition=sideways", "hand.thumb.opposition='sideways'"),
    ("object.shape=torus", "object.shape='torus'"),
    ("hand.object_anchor=[-0.008,0.05,0.0]", "overlaps"),
    ("hand.held_as=glued", "hand.held_as='glued'"),
    ("hand.collision_shape=mesh", "hand.collision_shape='mesh'"),
    ("hand.unreachable_links=[palm,no_such_link]", "hand.unreachable_links: link 'no_such_link' is not in"),
    ("hand.unreachable_links=[index_distal]", "hand.unreachable_links: 'index_distal' is a link of the index"),
    ("hand.couplings.0.joint=index_aa", "hand.couplings[0]: joint 'index_aa' is the DOF AA_I"),
    ("hand.couplings.0.master=index_mcp", "hand.couplings[0].master: joint 'index_mcp' is not one of the DOFs"),
])
def test_bad_physics_config_names_the_key(make_sim, override, needle):
    with pytest.raises(ConfigError) as err:
        make_sim(override)
    message = str(err.value)
    assert needle in message and "\n" not in message


def test_malformed_urdf_is_named(make_sim, tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ConfigError, match="not valid XML"):
        make_sim(f"hand.urdf={bad}")


def test_a_physics_step_at_which_the_pd_blows_up_is_detected(make_sim):
    sim = make_sim(FAR, "physics.pybullet.substeps.icub=1", "controller.armature_factor=1", "controller.gain_scale=1.0")
    with pytest.raises(PhysicsDiverged, match=r"physics\.pybullet\.substeps"):
        sim.run_trial(sim.hand.out_to_q_des(sine()))


def test_divergence_names_what_tripped_and_where(make_sim):
    """The one line a diverged run stops with says which check tripped, on which DOF."""
    sim = make_sim("hand=dlr")
    h = sim.hand
    q, qd = (h.q_min + h.q_max) / 2, np.zeros(4)
    q_out = q.copy()
    q_out[2] = h.q_max[2] + math.radians(12.5)                 # FE_T pushed 12.5° past its range
    with pytest.raises(PhysicsDiverged, match=r"step 7: FE_T pushed 12\.5° past its range \[0°, 90°\]"):
        sim.diverged(7, q_out.tolist(), qd.tolist())
    fast = qd.copy()
    fast[1] = -120.0
    with pytest.raises(PhysicsDiverged, match=r"AA_I at \|q̇\| 120 rad/s > controller\.max_joint_velocity"):
        sim.diverged(7, q.tolist(), fast.tolist())
    with pytest.raises(PhysicsDiverged, match=r"NaN in the joint state.*raise physics\.pybullet\.substeps\.dlr, now 2"):
        sim.diverged(7, [math.nan] * 4, qd.tolist())
