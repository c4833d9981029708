# The paper's actor-critic (Section 2.2, Appendix 7.2). Experts and selector are one logistic layer
# of n_outputs units (the CPG decides their meaning); the critic is one linear unit.
# Its keys, and their defaults (the paper's values), are ActorCriticConfig in cpg_lab/config/schema.py:
#   eta_actor 0.1 (η_A, Eq 8), eta_critic 0.1 (η_E, Eq 7), bias false (Eq 2 has none),
#   noise {start 0.5, end 0.05, anneal_fraction 0.6} (Eq 3: n linear start → end over that fraction
#   of the trials, then constant), init {actor: uniform 0.1, critic: zeros} (initial weights),
#   seed_offset 0 (the PCG64 stream, seeded with run seed + seed_offset, draws the actor weights,
#   then the critic weights, then one noise vector per trial), input.max_size 0.036 (m: the size
#   that turns all eight units of the input code's size on, Section 2.2.1; every learner's).
# Set any of them here or on the command line (learner.eta_actor=0.2); `--cfg job` prints them all.
defaults:
  - /schema/learner/actor_critic@_here_
  - _self_

name: actor_critic
