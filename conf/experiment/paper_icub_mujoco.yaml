# @package _global_
# Table 3 of the paper on MuJoCo: paper_icub (the icub hand × 9 objects × 4 CPGs, 5000 trials, 5 seeds)
# with physics=mujoco and its calibrated hinge (docs/calibration.md, "MuJoCo"). Its own experiment name,
# so its folders are never the PyBullet grid's (outputs/multirun/paper_icub_mujoco).
#   PHYSICS=mujoco scripts/paper_grid.sh          (both hands; HANDS=icub for this one)
defaults:
  - paper_icub
  - override /physics: mujoco
experiment_name: paper_icub_mujoco
