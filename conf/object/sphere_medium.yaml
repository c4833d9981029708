# The paper's medium sphere: radius 0.032 m.
name: sphere_medium
shape: sphere
size: 0.032
