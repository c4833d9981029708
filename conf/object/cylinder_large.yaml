# The paper's large cylinder: radius 0.036 m.
name: cylinder_large
shape: cylinder
size: 0.036
