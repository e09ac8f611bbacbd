# A small 3D forest (trunks span the full height) for 3D planning tests.
generator: forest
dim: 3
bounds: {lower: [0, 0, 0], upper: [60, 20, 6]}
seed: 1
placement: jittered_grid
jitter: 0.8
radius: {mean: 0.25, stddev: 0.05, min: 0.15, max: 0.4}
density: {corridor_width: 3.0}
start: [2, 10, 2]
goal: [58, 10, 2]
clear_radius: 2
