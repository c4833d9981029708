# @package _global_
# PyBullet (the default engine): its step is controller.control_dt / hand.substeps, its solver
# controller.solver_iterations (docs/physics.md). The MuJoCo keys of the physics node stay null here.
physics:
  engine: pybullet
