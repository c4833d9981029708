# Pure random search: every trial y ~ U[0, 1]^n, independent of the rewards; the noise-free
# (greedy) proposal is the best sample so far. A floor any learner should beat.
# evaluation (trials.parquet) = the best reward before the trial, td = reward - evaluation.
name: random_search
seed_offset: 0     # the learner's PCG64 stream is seeded with run seed + seed_offset
