format: canopy_world
dim: 2
bounds: {lower: [0, 0], upper: [05, 5]}
start: [1, 2.5]
goal: [9, 2.5]
seed: 4
trees:
  - [3, 2, 0.3]
  - [6, 3.5, 0.25]
boxes:
  - {lower: [4, 0], upper: [5, 1]}
