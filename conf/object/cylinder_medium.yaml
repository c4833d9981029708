# The paper's medium cylinder: radius 0.032 m.
name: cylinder_medium
shape: cylinder
size: 0.032
