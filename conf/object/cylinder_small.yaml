# The paper's small cylinder: radius 0.028 m.
# 69.0 g, I = 2.7e-05 kg·m² about the hinge: object.hinge_damping at most 0.0054 (iCub, 2.5 ms step) / 0.0027 (DLR, 5 ms); docs/physics.md
name: cylinder_small
shape: cylinder
size: 0.028
