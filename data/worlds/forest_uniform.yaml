# A uniform forest: Poisson placement at 0.05 trees per square metre.
generator: forest
dim: 2
bounds: {lower: [0, 0], upper: [100, 20]}
seed: 1
placement: poisson
radius: {mean: 0.2, stddev: 0.05, min: 0.1, max: 0.4}
density: {trees_per_m2: 0.05}
start: [2, 10]
goal: [98, 10]
clear_radius: 2
