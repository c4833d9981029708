# CPG-M (paper Fig 2b): N1 drives FE_I and FE_T, N2 drives AA_I and ROT_T (O_T on iCub, AA_T on DLR).
# Learned: ν, R1, R2, C1, C2, φ12 (6 outputs). Schema: see S.yaml.
name: M
selector: false
shared_frequency: null
initial_phase: zero
constants: {a: 20.0, b: 20.0, w: 1.0}
ranges: {nu: [0.0, 6.0], R: [0.0, 1.0], C: [0.0, 2.0], phi: [-3.0, 3.0]}
experts:
  M:
    oscillators:
      N1: {drives: [FE_I, FE_T]}
      N2: {drives: [AA_I, ROT_T]}
    couplings:
      - {between: [N1, N2]}
