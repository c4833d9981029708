# The paper's medium cylinder: radius 0.032 m.
# 102.9 g, I = 5.27e-05 kg·m² about the hinge: object.hinge_damping at most 0.011 (iCub, 2.5 ms step) / 0.0053 (DLR, 5 ms); docs/physics.md
name: cylinder_medium
shape: cylinder
size: 0.032
