# @package _global_
# The size × opposition factorial (opposition_vs_size: the iCub hand at its own size and the DLR/HIT II's,
# its thumb opposition active or fixed; 72 runs of 5000 trials) on MuJoCo, with its calibrated hinge
# (docs/calibration.md, "MuJoCo"). Its own experiment name, so its folders are never the PyBullet
# factorial's (outputs/multirun/opposition_vs_size_mujoco); ≈ 1.4 core-hours.
#   scripts/sweep.sh results/opposition_vs_size_mujoco opposition_vs_size_mujoco
defaults:
  - opposition_vs_size
  - override /physics: mujoco
experiment_name: opposition_vs_size_mujoco
