# @package _global_
# CMA-ES on CPG-C beside the deep-RL baseline (docs/baselines.md): MuJoCo, both hands' small sphere and
# large cube, 5000 trials, 3 seeds (12 runs).
#   scripts/sweep.sh results/baselines baselines_cma_es
defaults:
  - override /learner: cma_es
  - override /cpg: C
  - override /physics: mujoco
experiment_name: baselines_cma_es
trials: 5000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      object: sphere_small,cube_large
      seed: 0,1,2
