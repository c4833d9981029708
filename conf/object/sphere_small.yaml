# The paper's small sphere: radius 0.028 m.
name: sphere_small
shape: sphere
size: 0.028
