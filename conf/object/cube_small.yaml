# The paper's small cube: edge 0.028 m.
name: cube_small
shape: cube
size: 0.028
