# The paper's large cube: edge 0.036 m.
# 23.3 g, I = 5.04e-06 kg·m² about the hinge: object.hinge_damping at most 0.001 (iCub, 2.5 ms step) / 0.0005 (DLR, 5 ms); docs/physics.md
name: cube_large
shape: cube
size: 0.036
