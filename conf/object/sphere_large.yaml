# The paper's large sphere: radius 0.036 m.
name: sphere_large
shape: sphere
size: 0.036
