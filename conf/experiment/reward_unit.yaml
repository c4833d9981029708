# @package _global_
# The reward unit's second calibration protocol (docs/calibration.md, "The reward unit, second
# protocol"): the small sphere on both hands × 4 CPGs, learned in turns and in radians per second
# (the radians runs are the paper grid's), 5000 trials, 3 seeds (48 runs).
#   scripts/sweep.sh results/reward_unit reward_unit
experiment_name: reward_unit
trials: 5000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      object: sphere_small
      cpg: S,M,C,H
      task.reward_unit: turn,rad_per_s
      seed: 0,1,2
