# The paper's small sphere: radius 0.028 m.
# 46.0 g, I = 1.44e-05 kg·m² about the hinge: object.hinge_damping at most 0.0029 (iCub, 2.5 ms step) / 0.0014 (DLR, 5 ms); docs/physics.md
name: sphere_small
shape: sphere
size: 0.028
