# @package _global_
# Size vs thumb opposition, apart (the paper's claim 5, docs/reproduction.md). The paper's hands differ in both at
# once. Here one kinematic model, the iCub hand, is run at its own size and scaled to the DLR/HIT II's
# (phalanges 105 mm vs 64.7 mm: × 1.62; masses × s³, inertias × s⁵), with its thumb opposition
# active or held at the DLR's 44° (then its abduction is the fourth DOF, as on the DLR).
# 2 sizes × 2 oppositions × 3 objects × 2 CPGs × 3 seeds = 72 runs of 5000 trials, the paper grid's
# (72 runs ≈ 9 core-hours on PyBullet). The same factorial on the free hinge at 2000 trials is kept in
# results/free_hinge_opposition_vs_size (+experiment=free_hinge, trials=2000, on the full
# physics model: conf/experiment/full_physics.yaml):
#   python run.py +experiment=opposition_vs_size -m hydra/launcher=joblib
#   scripts/sweep.sh results/opposition_vs_size opposition_vs_size   (seed by seed, resumable)
#   python -m analysis outputs/multirun/opposition_vs_size        (interaction plot + table)
defaults:
  - override /hand: icub
experiment_name: opposition_vs_size
trials: 5000
hand:
  thumb:
    fixed_opposition_deg: 44.0
hydra:
  sweeper:
    params:
      hand.scale: 1.0,1.62
      hand.thumb.opposition: active,fixed
      object: sphere_small,cylinder_medium,cube_large
      cpg: C,H
      seed: 0,1,2
