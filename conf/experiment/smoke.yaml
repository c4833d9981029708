# @package _global_
# The whole pipeline in seconds: two objects × two CPGs, few trials, short trials.
# python run.py +experiment=smoke -m
defaults:
  - override /hand: icub
experiment_name: smoke
trials: 6
checkpoint_every: 3
rollout_trials: [0, -1]
task:
  steps: 60
hydra:
  sweeper:
    params:
      object: sphere_small,cube_large
      cpg: S,H
      seed: 0
