# The paper's large cylinder: radius 0.036 m.
# 146.6 g, I = 9.5e-05 kg·m² about the hinge: object.hinge_damping at most 0.019 (iCub, 2.5 ms step) / 0.0095 (DLR, 5 ms); docs/physics.md
name: cylinder_large
shape: cylinder
size: 0.036
