# The paper's actor-critic (Section 2.2, Appendix 7.2). Experts and selector are one logistic layer
# of n_outputs units (the CPG decides their meaning); the critic is one linear unit.
name: actor_critic
eta_actor: 0.1     # η_A, Eq 8 (must be > 0)
eta_critic: 0.1    # η_E, Eq 7 (must be > 0)
bias: false        # the paper's Eq 2 has no bias input; true appends a constant 1 to x
noise:             # Eq 3: N ~ U[-n, n] per unit, n linear start → end over the first anneal_fraction
  start: 0.5       #   of the trials, then constant
  end: 0.05
  anneal_fraction: 0.6
init:              # initial weights (the paper: "initially random"); uniform U[-scale, scale],
  actor: {distribution: uniform, scale: 0.1}   # normal N(0, scale²) or zeros
  critic: {distribution: zeros, scale: 0.0}
seed_offset: 0     # the learner's PCG64 stream is seeded with run seed + seed_offset; it draws the
                   # actor weights, then the critic weights, then one noise vector per trial
