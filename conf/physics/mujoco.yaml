# @package _global_
# MuJoCo: the same URDFs, hand, object and controller values as PyBullet; below only what has no
# one-to-one meaning in PyBullet. Why each value is what it is, with its measurements: docs/physics.md, "MuJoCo".
physics:
  engine: mujoco
  mujoco:
    # per hand, the largest step dividing the 10 ms control step at which tracking, couplings and holding stay in tolerance
    timestep:
      icub: 0.0025
      dlr: 0.005
    integrator: implicitfast  # Eq 13's −Kd q̇ and joint damping implicit: what lets the step be large
    solver: Newton          # MuJoCo's default
    iterations: 50          # an upper bound: Newton stops at `tolerance` long before it here
    ls_iterations: 50
    tolerance: 1.0e-8       # MuJoCo's default
    cone: elliptic          # Coulomb's cone; a contact's normal force is one solver variable
    impratio: 1.0           # MuJoCo's default
    solref: [0.02, 1.0]     # contacts: MuJoCo's default softness (no one-to-one translation of PyBullet's ERP)
    solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
    equality_solref: [0.005, 1.0]   # couplings and motor-held joints: as stiff as the step allows (two steps)
    equality_solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
    limit_solref: [0.005, 1.0]      # range limits: as stiff as the step allows, so a pushed DOF stays within 3°
    # the hinge's Coulomb friction (its frictionloss) held to PyBullet's law below its bound: the hinge's row only
    hinge_friction_solref: [0.005, 1.0]
    hinge_friction_solimp: [0.9999, 0.9999, 0.001, 0.5, 2.0]
