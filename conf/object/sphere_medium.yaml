# The paper's medium sphere: radius 0.032 m.
# 68.6 g, I = 2.81e-05 kg·m² about the hinge: object.hinge_damping at most 0.0056 (iCub, 2.5 ms step) / 0.0028 (DLR, 5 ms); docs/physics.md
name: sphere_medium
shape: sphere
size: 0.032
