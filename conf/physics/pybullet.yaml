# @package _global_
# PyBullet (the default engine) and its own settings (docs/physics.md).
physics:
  engine: pybullet
  pybullet:
    substeps:             # physics steps per 10 ms control step, per hand
      icub: 4             # 2.5 ms: stable, and within 1% of 1/600 s on the object's rotation
      dlr: 2              # 5 ms
    solver_iterations: 50  # Bullet's default: 20 changed the iCub's tracking and impacts
