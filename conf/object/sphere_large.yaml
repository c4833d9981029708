# The paper's large sphere: radius 0.036 m.
# 97.7 g, I = 5.07e-05 kg·m² about the hinge: object.hinge_damping at most 0.01 (iCub, 2.5 ms step) / 0.0051 (DLR, 5 ms); docs/physics.md
name: sphere_large
shape: sphere
size: 0.036
