generator: forest
dim: 3
bounds: {lower: [0, 0, 0], upper: [30, 20, 5]}
placement: jittered_grid
jitter: 0.5
radius: {mean: 0.3}
density: {trees_per_m2: 0.1}
