# @package _global_
# Table 4 of the paper on MuJoCo: paper_dlr (the dlr hand × 9 objects × 4 CPGs, 5000 trials, 5 seeds)
# with physics=mujoco and its calibrated hinge (docs/calibration.md, "MuJoCo"). Its own experiment name,
# so its folders are never the PyBullet grid's (outputs/multirun/paper_dlr_mujoco).
#   PHYSICS=mujoco scripts/paper_grid.sh          (both hands; HANDS=dlr for this one)
defaults:
  - paper_dlr
  - override /physics: mujoco
experiment_name: paper_dlr_mujoco
