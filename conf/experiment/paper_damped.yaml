# @package _global_
# Modelling ablation (docs/reproduction.md), the whole grid: Tables 3 and 4 with the hinge damped at 1e-2 N·m·s/rad
# instead of free. Why: at 1e-2 the rewards come out at the paper's scale and its best CPGs use the
# thumb in turn with the index (scripts/finger_probe.py; the hinge_damping ablation's third level,
# docs/reproduction.md). Both hands × 9 objects × 4 CPGs × seeds, 2000 trials (as the other ablations:
# the exploration noise reaches its floor at 60% of the trials whatever their number).
# 72 runs a seed, ~3.4 core-hours:
#   scripts/sweep.sh results/paper_damped paper_damped     (SEEDS="0" for one seed)
#   python -m analysis outputs/multirun/paper_damped
experiment_name: paper_damped
trials: 2000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      object.hinge_damping: 0.01
      object: sphere_small,sphere_medium,sphere_large,cylinder_small,cylinder_medium,cylinder_large,cube_small,cube_medium,cube_large
      cpg: S,M,C,H
      seed: 0,1,2
