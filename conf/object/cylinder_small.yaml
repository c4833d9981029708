# The paper's small cylinder: radius 0.028 m.
name: cylinder_small
shape: cylinder
size: 0.028
