# CMA-ES (the `cma` package) over the n outputs y in [0, 1] (cma's bounds [0, 1]); one optimiser per
# input code. cma asks a population at a time: the learner serves one candidate per trial and tells
# cma the population (fitness = -reward) when its last reward is in. td and evaluation are NaN;
# noise (trials.parquet) is cma's global step size sigma.
# Its keys and defaults are CmaEsConfig in cpg_lab/config/schema.py: x0 0.5 (the initial mean, one
# number or a list of n_outputs in [0, 1]), sigma0 0.25 (the initial step size), popsize null (cma's
# 4 + floor(3 ln n)), seed_offset 0 (cma's N(0,1) numbers come from a private RandomState seeded with
# run seed + seed_offset), options {} (further cma.CMAOptions, e.g. {CMA_diagonal: true}; not
# bounds/popsize/seed/randn/verbose/verb_log/verb_disp, which the learner sets itself),
# input.max_size 0.036 (m: the size that turns all eight units of the input code's size on; every learner's).
defaults:
  - /schema/learner/cma_es@_here_
  - _self_

name: cma_es
