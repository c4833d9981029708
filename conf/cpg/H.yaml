# CPG-H (Eqs 4-5): a selector gates the experts C, M and S, each running its own oscillators; their
# outs are mixed, out = Σ_j s_j out_j. The defaults list merges C.yaml, M.yaml and S.yaml into this
# package, so `experts` holds all three definitions (not repeated here); the keys below win.
# ONE frequency for all oscillators (the paper does not say whose): `shared_frequency` names the
# expert whose ν is learned; the other experts get no ν output (so M has 5 outputs and S 2, as in
# the paper's Section 2.2.1). Outputs: 12 + 5 + 2 + 3 gates = 22.
defaults:
  - C
  - M
  - S
  - _self_

name: H
selector: true
shared_frequency: C
initial_phase: zero
