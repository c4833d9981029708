# Pure random search: every trial y ~ U[0, 1]^n, independent of the rewards; the noise-free
# (greedy) proposal is the best sample so far. A floor any learner should beat.
# evaluation (trials.parquet) = the best reward before the trial, td = reward - evaluation.
# Its keys and defaults are RandomSearchConfig in cpg_lab/config/schema.py: seed_offset 0 (the
# PCG64 stream is seeded with run seed + seed_offset), input.max_size 0.036 (m: the size that turns
# all eight units of the input code's size on; every learner's).
defaults:
  - /schema/learner/random_search@_here_
  - _self_

name: random_search
