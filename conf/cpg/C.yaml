# CPG-C (paper Fig 2a): N1 → FE_I, N2 → AA_I, N3 → FE_T, N4 → ROT_T (O_T on iCub, AA_T on DLR).
# Learned: ν, R1-R4, C1-C4, φ12, φ13, φ34 (12 outputs). Schema: see S.yaml.
name: C
selector: false
shared_frequency: null
initial_phase: zero
constants: {a: 20.0, b: 20.0, w: 1.0}
ranges: {nu: [0.0, 6.0], R: [0.0, 1.0], C: [0.0, 2.0], phi: [-3.0, 3.0]}
experts:
  C:
    oscillators:
      N1: {drives: [FE_I]}
      N2: {drives: [AA_I]}
      N3: {drives: [FE_T]}
      N4: {drives: [ROT_T]}
    couplings:
      - {between: [N1, N2]}
      - {between: [N1, N3]}
      - {between: [N3, N4]}
