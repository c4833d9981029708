# @package _global_
# Modelling ablation (docs/reproduction.md): how the oscillators' phases start. By default every trial starts at
# θ = 0 (cpg.initial_phase: zero) and, with w = 1, coupled phases lock slowly (median ~200 of a
# trial's 300 steps), so the learned phase lags φ — what lets a CPG coordinate the thumb with the
# index — shape only the end of a trial. `locked` starts them at their lags (docs/cpg_and_learner.md).
# The grid's claims 3–4 (the best CPG alternates thumb and index; CPG-H best and fastest) are asked
# again at both levels, on the cells of the hinge_damping ablation: both hands × small/large sphere
# and small cube × CPG-C, -H (CPG-S has one oscillator: nothing to lock) × seeds, 2000 trials.
# 2 hands × 2 starts × 3 objects × 2 CPGs = 24 runs a seed, ~1.6 core-hours:
#   scripts/sweep.sh results/initial_phase initial_phase   (SEEDS="0" for one seed)
#   python -m analysis outputs/multirun/initial_phase      (a table section per level)
experiment_name: initial_phase
trials: 2000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      cpg.initial_phase: zero,locked
      object: sphere_small,sphere_large,cube_small
      cpg: C,H
      seed: 0,1,2
