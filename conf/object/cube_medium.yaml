# The paper's medium cube: edge 0.032 m.
# 16.4 g, I = 2.8e-06 kg·m² about the hinge: object.hinge_damping at most 0.00056 (iCub, 2.5 ms step) / 0.00028 (DLR, 5 ms); docs/physics.md
name: cube_medium
shape: cube
size: 0.032
