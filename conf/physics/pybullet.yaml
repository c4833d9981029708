# @package _global_
# PyBullet (the default engine): its step is controller.control_dt / hand.substeps, its solver
# controller.solver_iterations (docs/physics.md). The MuJoCo keys of the physics node stay null here.
physics:
  engine: pybullet
# The paper's task as docs/calibration.md's rule chose it on this engine (13,500 index-rhythm trials,
# analysis/reference/calibration): the hinge resists with 0.01 N·m of Coulomb friction, the least of the
# ladder at which the object turns while touched on all 18 cells (median coast ≤ 0.28; 3e-3: 17 of 18)
# and one finger still turns every object (best rhythm 2.5–16 rad); the reward is the rotation in radians
# (8.16 rad on the iCub's small sphere against the paper's 4.75: |log ratio| 0.54, rad_per_s 0.56).
# Set after the object group, so that +experiment=NAME and a command-line object.hinge_friction= win.
object:
  hinge_friction: 0.01
task:
  reward_unit: rad
