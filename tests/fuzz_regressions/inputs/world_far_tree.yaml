dim: 2
bounds: {lower: [0, 0], upper: [10, 10]}
trees:
  - [1e300, 0, 1]
