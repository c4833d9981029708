"""The hinge's resistance against its discrete laws, on the hinge alone (no hand), with the real PyBullet.

Every object of conf/object/ at both hands' physics steps (controller.control_dt / physics.pybullet.substeps), spun
and released: a free hinge keeps its speed; Coulomb friction (the velocity motor) slows it linearly at
α = F/I, stops it and holds it; viscous damping decays it as (1 − x)^n, x = dt·c/I, never reversing it,
and is refused where x > MAX_DAMPING_STEP (docs/physics.md, "The objects").
"""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import HANDS, OBJECTS, ROOT, compose_config
from cpg_lab.config.errors import ConfigError
from cpg_lab.sim.client import make_client
from cpg_lab.sim.pybullet_engine import load_object
from cpg_lab.model.objects import (MAX_DAMPING_STEP, HingedObject, coulomb_speed, damped_speed, damping_step, physics_step,
                                 object_mass_and_inertia)

OMEGA0 = 5.0  # rad/s: a flick's speed (free-hinge rollouts turn at 10–20 rad/s)
SECONDS = 0.1
STOP = 0.047  # s: the friction test's stopping time


@pytest.fixture(scope="module")
def configs():
    """object → composed config (its object node and the controller, which no hand changes); and
    hand → its physics step, as Simulation computes it."""
    objects = {obj: compose_config([f"object={obj}", "object.hinge_friction=0"]) for obj in OBJECTS}
    hands = {hand: compose_config([f"hand={hand}"]) for hand in HANDS}
    steps = {hand: physics_step(cfg) for hand, cfg in hands.items()}
    return objects, steps


def inertia_of(cfg) -> float:
    return float(object_mass_and_inertia(cfg.object)[1][2])


def spin(cfg, dt, omega0=OMEGA0, seconds=SECONDS, friction=0.0, damping=0.0, torque=0.0):
    """The object alone on its hinge, spun at omega0 and released: ω after each physics step.
    `torque` (N·m about the hinge) is applied as a couple of forces on the link at every step."""
    obj = cfg.object.copy()
    obj.hinge_friction, obj.hinge_damping = friction, damping
    ctrl = cfg.controller
    client = make_client(dt, list(ctrl.gravity), int(cfg.physics.pybullet.solver_iterations))
    try:
        body = load_object(client, HingedObject.of(obj, [0.0, 0.0, 0.0]), dt)
        client.resetJointState(body, 0, 0.0, omega0)
        omegas = []
        for _ in range(round(seconds / dt)):
            if torque:
                half = torque / (2 * 0.01)  # two opposite forces, each at 1 cm from the axis
                client.applyExternalForce(body, 0, [0, half, 0], [0.01, 0, 0], client.LINK_FRAME)
                client.applyExternalForce(body, 0, [0, -half, 0], [-0.01, 0, 0], client.LINK_FRAME)
            client.stepSimulation()
            omegas.append(client.getJointState(body, 0)[1])
        return np.array(omegas)
    finally:
        client.disconnect()


def iterate(law, omega0, n):
    """n steps of a one-step law from omega0."""
    out, omega = [], omega0
    for _ in range(n):
        omega = law(omega)
        out.append(omega)
    return np.array(out)


@pytest.mark.slow
@pytest.mark.parametrize("hand", HANDS)
def test_free_hinge_keeps_its_speed(configs, hand):
    objects, steps = configs
    for obj in OBJECTS:
        omegas = spin(objects[obj], steps[hand])
        assert np.all(omegas == OMEGA0), f"{hand} {obj}: free hinge at {omegas[-1]} rad/s after {SECONDS} s"


@pytest.mark.parametrize("hand", HANDS)
def test_coulomb_friction_decays_linearly_stops_and_stays_stopped(configs, hand):
    """F chosen per object to stop a 5 rad/s spin in 47 ms (between two steps, so round-off cannot blur
    which): ω_n = ω0 − n·dt·F/I down to 0, then exactly 0 for the rest of 0.1 s; also spun the other way."""
    objects, steps = configs
    dt = steps[hand]
    for obj in OBJECTS:
        inertia = inertia_of(objects[obj])
        force = inertia * OMEGA0 / STOP
        for omega0 in (OMEGA0, -OMEGA0):
            omegas = spin(objects[obj], dt, omega0=omega0, friction=force)
            n = np.arange(1, len(omegas) + 1)
            linear = np.sign(omega0) * np.maximum(abs(omega0) - n * dt * force / inertia, 0.0)
            law = iterate(lambda w: coulomb_speed(w, force, inertia, dt), omega0, len(omegas))
            np.testing.assert_allclose(law, linear, rtol=0, atol=1e-12)
            np.testing.assert_allclose(omegas, linear, rtol=0, atol=1e-9 * OMEGA0, err_msg=f"{hand} {obj}")
            stopped = linear == 0.0
            first = np.argmax(stopped)
            assert first == math.ceil(STOP / dt) - 1
            # the step that stops it lands on 0 to round-off (±3e-17 seen); from then on exactly 0
            assert abs(omegas[first]) < 1e-12 and np.all(omegas[first + 1:] == 0.0), f"{hand} {obj}: moves"
            assert np.all(np.abs(omegas[~stopped]) > 0), f"{hand} {obj}: stopped early"


def test_friction_holds_below_its_force_and_slips_above(configs):
    """Coulomb: a torque below F leaves the object still; above it, it accelerates at (τ − F)/I."""
    objects, steps = configs
    cfg, dt = objects["sphere_large"], steps["icub"]
    inertia, force = inertia_of(cfg), 1e-3
    held = spin(cfg, dt, omega0=0.0, friction=force, torque=0.9 * force)
    assert np.all(np.abs(held) < 1e-12)
    slipping = spin(cfg, dt, omega0=0.0, friction=force, torque=2 * force)
    n = np.arange(1, len(slipping) + 1)
    np.testing.assert_allclose(slipping, n * dt * force / inertia, rtol=1e-6)


@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("x", [0.1, 0.49])
def test_viscous_damping_decays_exponentially_and_never_reverses(configs, hand, x):
    """c = x·I/dt: PyBullet's explicit damper gives ω_n = ω0 (1 − x)^n exactly (to round-off); that is an
    exponential whose rate −ln(1 − x)/dt lies between the continuous law's c/I and c/I·(−ln(1 − x)/x)
    (1.054 at x = 0.1, 1.374 at 0.49): the tolerance against e^(−ct/I) the discrete law allows."""
    objects, steps = configs
    dt = steps[hand]
    for obj in OBJECTS:
        inertia = inertia_of(objects[obj])
        damping = x * inertia / dt
        omegas = spin(objects[obj], dt, damping=damping)
        assert np.all(omegas > 0) and np.all(np.diff(omegas) < 0), f"{hand} {obj}: reversed or not decaying"
        law = iterate(lambda w: damped_speed(w, damping_step(damping, inertia, dt)), OMEGA0, len(omegas))
        np.testing.assert_allclose(omegas, law, rtol=1e-9, err_msg=f"{hand} {obj}")
        rate = -np.log(omegas[-1] / OMEGA0) / (len(omegas) * dt)
        continuous = damping / inertia
        assert continuous <= rate <= continuous * (-math.log(1 - x) / x) * (1 + 1e-9), (hand, obj, rate)


def test_damping_with_friction_is_the_damper_then_the_motor(configs):
    """Both at once: each step the explicit damper, then the friction motor (a constraint, solved after)."""
    objects, steps = configs
    cfg, dt = objects["cube_large"], steps["dlr"]
    inertia = inertia_of(cfg)
    damping, force = 0.3 * inertia / dt, inertia * OMEGA0 / 0.2
    omegas = spin(cfg, dt, damping=damping, friction=force)
    x = damping_step(damping, inertia, dt)
    law = iterate(lambda w: coulomb_speed(damped_speed(w, x), force, inertia, dt), OMEGA0, len(omegas))
    np.testing.assert_allclose(omegas, law, rtol=0, atol=1e-9 * OMEGA0)
    assert omegas[-1] == 0.0 and np.all(omegas >= 0)


@pytest.mark.parametrize("hand", HANDS)
def test_damping_the_step_cannot_carry_is_refused(configs, hand):
    """Past MAX_DAMPING_STEP the build refuses, naming the key, the step and the largest damping it takes;
    just below it builds."""
    objects, steps = configs
    dt = steps[hand]
    for obj in OBJECTS:
        limit = MAX_DAMPING_STEP * inertia_of(objects[obj]) / dt
        spin(objects[obj], dt, damping=0.99 * limit, seconds=dt)
        with pytest.raises(ConfigError) as err:
            spin(objects[obj], dt, damping=1.01 * limit, seconds=dt)
        message = str(err.value)
        assert message.startswith(f"object.hinge_damping={1.01 * limit}: dt·c/I = ")
        assert f"at the {dt * 1e3:g} ms physics step" in message and f"≤ {limit:.3g}" in message
        assert "\n" not in message


def test_the_refused_damper_is_unstable(configs):
    """What the refusal prevents: the small cube at the iCub's 2.5 ms step, c = 1e-2 (x = 17.4), spun at
    5 rad/s, set on PyBullet's jointDamping directly: one step gives 5·(1 − x) = −82 rad/s, the next
    Bullet's 100 rad/s clamp."""
    objects, steps = configs
    cfg, dt = objects["cube_small"], steps["icub"]
    inertia = inertia_of(cfg)
    ctrl = cfg.controller
    client = make_client(dt, list(ctrl.gravity), int(cfg.physics.pybullet.solver_iterations))
    try:
        body = load_object(client, HingedObject.of(cfg.object, [0.0, 0.0, 0.0]), dt)
        client.changeDynamics(body, 0, jointDamping=1e-2)
        client.resetJointState(body, 0, 0.0, OMEGA0)
        omegas = []
        for _ in range(2):
            client.stepSimulation()
            omegas.append(client.getJointState(body, 0)[1])
    finally:
        client.disconnect()
    x = damping_step(1e-2, inertia, dt)
    assert x == pytest.approx(17.43, abs=0.01)  # past 2: the explicit step grows the spin
    assert omegas[0] == pytest.approx(damped_speed(OMEGA0, x), rel=1e-9) and omegas[0] < -80
    assert abs(omegas[1]) == pytest.approx(100.0)


@pytest.mark.slow
@pytest.mark.parametrize("args, needle", [
    (["object.hinge_friction=-0.001"], "error: object.hinge_friction=-0.001: must be ≥ 0"),
    (["object.hinge_damping=-0.001"], "error: object.hinge_damping=-0.001: must be ≥ 0"),
    (["hand=dlr", "object=cube_small", "object.hinge_damping=0.001"],
     "error: object.hinge_damping=0.001: dt·c/I = 3.49 on cube_small"),
])
def test_bad_hinge_input_is_one_line_before_any_trial(tmp_path, args, needle):
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), *args, "trials=2", "task.steps=20"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr[-2000:]
    lines = [line for line in res.stderr.splitlines()  # PyBullet's banner aside
             if line.strip() and not line.startswith("pybullet build time")]
    assert len(lines) == 1 and lines[0].startswith(needle), res.stderr[-2000:]
    assert not list(tmp_path.rglob("trials.parquet")) and not list(tmp_path.rglob("checkpoint.npz"))
