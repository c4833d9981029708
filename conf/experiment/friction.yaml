# @package _global_
# Modelling ablation (docs/reproduction.md): the contact friction. Not in the paper; ours is 1.0 on the object and
# on the fingers (Bullet multiplies them: μ = 1.0; docs/physics.md). Asked: does a slipperier contact
# (object.friction 0.3 → μ 0.3) change which CPG wins, and whether the best one uses the thumb in turn
# with the index (claim 3)? The cells of the hinge_damping ablation: both hands × small/large sphere and
# small cube × CPG-S, -C, -H × seeds, 2000 trials. Its 1.0 level is the hinge ablation's free runs
# (the same config and seed: the loader counts such a copy once), so a seed needs only the 0.3 level:
# 2 hands × 3 objects × 3 CPGs = 18 runs a seed, ~0.8 core-hours:
#   python run.py +experiment=friction -m seed=0 object.friction=0.3 hydra/launcher=joblib
#   python -m analysis outputs/multirun/friction results/hinge_damping/hinge_damping/*object.hinge_damping=0.0*
experiment_name: friction
trials: 2000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      object.friction: 0.3,1.0
      object: sphere_small,sphere_large,cube_small
      cpg: S,C,H
      seed: 0,1,2
