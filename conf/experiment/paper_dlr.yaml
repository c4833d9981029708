# @package _global_
# Table 4 of the paper: the dlr hand × 9 objects × 4 CPGs, 5000 trials, 5 seeds (180 runs).
# python run.py +experiment=paper_dlr -m                    (add hydra/launcher=joblib for both cores)
defaults:
  - override /hand: dlr
experiment_name: paper_dlr
trials: 5000
hydra:
  sweeper:
    params:
      object: sphere_small,sphere_medium,sphere_large,cylinder_small,cylinder_medium,cylinder_large,cube_small,cube_medium,cube_large
      cpg: S,M,C,H
      seed: 0,1,2,3,4
