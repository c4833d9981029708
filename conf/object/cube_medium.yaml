# The paper's medium cube: edge 0.032 m.
name: cube_medium
shape: cube
size: 0.032
