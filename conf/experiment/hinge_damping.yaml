# @package _global_
# Modelling ablation (docs/reproduction.md): does the free hinge decide which of the paper's claims hold?
# Our hinge is frictionless (the paper's "free in the hinge", object.hinge_damping 0): a flicked object keeps its speed, and
# the rewards come out ×10–30 the paper's. Here the grid's claims are re-asked with a damped hinge
# (1e-3 N·m·s/rad: ~3× the paper's scale in the 1000-trial ablation, docs/reproduction.md) beside the
# free one, at equal trials: both hands × small/large sphere and small cube (claims 1–3: iCub > DLR,
# size trends, H vs C, DLR cubes) × CPG-S, -C, -H × seeds; 2000 trials (as opposition_vs_size).
# 1e-2 (where scripts/finger_probe.py finds the paper's reward scale, where a thumb rhythm added to the
# index's pays and the best trials alternate) is the third level.
# 2 hands × 3 dampings × 3 objects × 3 CPGs = 54 runs a seed, ~2.3 core-hours:
#   scripts/sweep.sh results/hinge_damping hinge_damping     (SEEDS="0" for one seed)
#   python -m analysis outputs/multirun/hinge_damping       (a table section per damping level)
experiment_name: hinge_damping
trials: 2000
hydra:
  sweeper:
    params:
      hand: icub,dlr
      object.hinge_damping: 0.0,0.001,0.01
      object: sphere_small,sphere_large,cube_small
      cpg: S,C,H
      seed: 0,1,2
