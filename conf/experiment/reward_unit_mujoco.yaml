# @package _global_
# reward_unit on MuJoCo (docs/calibration.md, "The reward unit, second protocol"), in folders of its own.
#   scripts/sweep.sh results/reward_unit_mujoco reward_unit_mujoco
defaults:
  - reward_unit
  - override /physics: mujoco
experiment_name: reward_unit_mujoco
