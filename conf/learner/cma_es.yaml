# CMA-ES (the `cma` package) over the n outputs y in [0, 1] (cma's bounds [0, 1]); one optimiser per
# input code. cma asks a population at a time: the learner serves one candidate per trial and tells
# cma the population (fitness = -reward) when its last reward is in. td and evaluation are NaN;
# noise (trials.parquet) is cma's global step size sigma.
name: cma_es
x0: 0.5            # the initial mean: one number for every output, or a list of n_outputs, in [0, 1]
sigma0: 0.25       # the initial step size sigma (must be > 0); about a quarter of the [0, 1] range
popsize: null      # candidates per generation (an integer >= 2); null: cma's 4 + floor(3 ln n)
seed_offset: 0     # cma's N(0,1) numbers come from a private RandomState seeded with
                   # run seed + seed_offset (as cma's `seed` option would seed numpy's global one)
options: {}        # further cma.CMAOptions, e.g. {CMA_diagonal: true}; not bounds/popsize/seed/
                   # randn/verbose/verb_log/verb_disp, which the learner sets itself
