# The paper's large cube: edge 0.036 m.
name: cube_large
shape: cube
size: 0.036
