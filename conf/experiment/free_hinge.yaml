# @package _global_
# The free hinge: nothing resists the object's turning, so one flick keeps it spinning for the rest of the
# trial (docs/calibration.md says why the paper's hinge resists). The reading the reference grid under
# results/free_hinge was made with (on the full physics model: add the overrides of
# conf/experiment/full_physics.yaml to repeat it exactly).
#   python run.py +experiment=free_hinge
experiment_name: free_hinge
object:
  hinge_friction: 0.0
task:
  reward_unit: rad   # the unit before the calibration, so the reading stays whole
