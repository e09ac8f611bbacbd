format: canopy_world
dim: 3
bounds:
  lower: [0, 0, 0]
  upper: [12, 8, 6]
start: [1, 4, 1.5]
goal: [11, 4, 1.5]
seed: 3
trees:
  - [4, 4, 0.3]
  - [7, 2, 0.25, 0, 4.5]
spheres:
  - [7, 2, 4.8, 1.2]
boxes:
  - {lower: [2, 1, 0], upper: [6, 1.4, 0.5]}
