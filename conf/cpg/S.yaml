# CPG-S (paper Fig 2c): one oscillator N1 drives every DOF slot. Learned: ν, R1, C1 (3 outputs).
# Schema (same for every CPG, see docs/cpg_and_learner.md): experts → oscillators (slots driven,
# optional R/C override) and couplings (pairs with a phase lag); a value [lo, hi] is learned over
# that range, a number is fixed; anything omitted takes `ranges` / `constants`.
name: S
selector: false          # true: a selector gates the experts (Eqs 4-5)
shared_frequency: null   # null: each expert learns its own ν; an expert's name: its ν drives all
initial_phase: zero      # zero: θ starts at 0 | locked: θ starts at the desired phase offsets
constants: {a: 20.0, b: 20.0, w: 1.0}                               # Appendix 7.2
ranges: {nu: [0.0, 6.0], R: [0.0, 1.0], C: [0.0, 2.0], phi: [-3.0, 3.0]}   # Appendix 7.2 (ν Hz, φ rad)
experts:
  S:
    oscillators:
      N1: {drives: [FE_I, AA_I, FE_T, ROT_T]}
    couplings: []
