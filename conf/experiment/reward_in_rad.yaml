# @package _global_
# The reward in radians, the reading before the reward unit's second protocol (docs/calibration.md,
# "The reward unit, second protocol"): the reading the grids under results/paper_grid_rad and
# results/paper_grid_rad_mujoco were made with. Alone it is the default run in radians:
#   python run.py +experiment=reward_in_rad
# and with an experiment's sweep, its runs in radians (the folder name says so):
#   python run.py +experiment=paper_dlr -m task.reward_unit=rad seed=0
experiment_name: reward_in_rad
task:
  reward_unit: rad
