# @package _global_
# Other learners on the paper's ask/tell interface (docs/cpg_and_learner.md): CMA-ES and random search (the
# floor) on the iCub, CPG-H, against the paper grid's actor-critic runs of the same cells (5000 trials,
# seeds 0–2: results/free_hinge/paper_icub). Load both and the analysis draws
# learners_icub (curves cut to equal trial counts) and learners.csv (docs/analysis.md):
#   python run.py +experiment=learners -m hydra/launcher=joblib
#   python -m analysis outputs/multirun/learners results/free_hinge/paper_icub
defaults:
  - override /hand: icub
  - override /cpg: H
experiment_name: learners
hydra:
  sweeper:
    params:
      learner: cma_es,random_search
      object: sphere_small,cylinder_medium,cube_large
      seed: 0,1,2
