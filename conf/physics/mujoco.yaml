# @package _global_
# MuJoCo (docs/physics.md, "MuJoCo"): the same URDFs, hand, object and controller values as PyBullet;
# below only what has no one-to-one meaning in PyBullet, each with its reason.
physics:
  engine: mujoco
  # Per hand, the largest step (a divisor of the 10 ms control step) at which tracking, the blocked
  # finger's torque balance, the random-target range bound and the 1° coupling and holding tolerances of
  # tests/test_engines.py hold (docs/physics.md, "MuJoCo", gives the measurements): the iCub's light
  # thumb needs 2.5 ms (at 5 ms its coupled index DIP strays 2.3°, its motor-held thumb abduction
  # 2.0°), the DLR 5 ms (at 10 ms its coupled DIP strays 2.0°).
  timestep:
    icub: 0.0025
    dlr: 0.005
  # Eq 13's −Kd q̇ and the joints' damping integrated implicitly (velocity derivatives of the
  # actuators and passive forces; Coriolis terms left explicit), which is what lets the step be large.
  integrator: implicitfast
  solver: Newton          # MuJoCo's default: converges in a few iterations on a model this small
  iterations: 50          # an upper bound; Newton stops at `tolerance` long before it on these scenes
  ls_iterations: 50
  tolerance: 1.0e-8       # MuJoCo's default
  # Coulomb's cone, as PyBullet's friction model approximates it; the normal force of a contact is then
  # one solver variable (the rollout's force.index / force.thumb).
  cone: elliptic
  impratio: 1.0           # MuJoCo's default: friction as soft as the normal direction
  # Contact softness: MuJoCo's default time constant and damping ratio (a contact behaves as a critically
  # damped spring of 20 ms, ≥ 2 steps as MuJoCo requires), and its default impedance. PyBullet's contacts
  # are hard with an ERP instead; there is no one-to-one translation.
  solref: [0.02, 1.0]
  solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  # The coupled distal joints (and held joints, with hand.held_as: motor) are equality constraints, as stiff as the step
  # allows: MuJoCo raises a time constant below two steps to two steps (5 ms at 2.5 ms, 10 ms at 5 ms).
  equality_solref: [0.005, 1.0]
  equality_solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  # The joints' range limits, as stiff as the step allows (as above), so that a DOF pushed by a contact
  # stays within 3° past its range, as on PyBullet (MuJoCo's default, 20 ms, lets the iCub's go 3.4°).
  limit_solref: [0.005, 1.0]
  # The object hinge's Coulomb friction (object.hinge_friction, its frictionloss) held to PyBullet's law:
  # below its bound it holds (docs/physics.md, "MuJoCo": the criterion). Under a steady torque τ below the
  # bound a friction row creeps at (1 − d)/d · τ/(I b), with d = solimp[0] and b = 2/(solimp[1] · solref[0]);
  # at MuJoCo's defaults (0.9, 0.95, 20 ms) a damper, 0.37 rad/s on the small sphere under half of 0.01 N·m. Here d at MuJoCo's ceiling (0.9999) and the time constant two steps,
  # the least MuJoCo takes (5 ms at 2.5 ms, 10 ms at 5 ms): a sliding hinge stops within a step, and the
  # creep left is 1e-4 · dt · τ/I. The hinge's own row only: the contacts keep their softness above.
  # (solimp's width, midpoint and power do nothing on a friction row, which has no position residual.)
  hinge_friction_solref: [0.005, 1.0]
  hinge_friction_solimp: [0.9999, 0.9999, 0.001, 0.5, 2.0]
# PyBullet's own step and solver: not used by MuJoCo, so set to 0 here, and a value given under
# physics=mujoco is refused (cpg_lab/sim/engines.py).
hand:
  substeps: 0
controller:
  solver_iterations: 0
