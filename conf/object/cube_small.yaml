# The paper's small cube: edge 0.028 m.
# 11.0 g, I = 1.43e-06 kg·m² about the hinge: object.hinge_damping at most 0.00029 (iCub, 2.5 ms step) / 0.00014 (DLR, 5 ms); docs/physics.md
name: cube_small
shape: cube
size: 0.028
