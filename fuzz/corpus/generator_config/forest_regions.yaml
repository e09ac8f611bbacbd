generator: forest
dim: 2
bounds: {lower: [0, -10], upper: [60, 10]}
seed: 7
placement: hard_core
min_gap: 0.5
radius: {mean: 0.2, stddev: 0.05, min: 0.1, max: 0.4}
regions:
  - {x_min: 0, x_max: 20, density: {trees_per_m2: 0.05}}
  - {x_min: 20, x_max: 40, density: {mean_free_path: 8}}
  - {x_min: 40, x_max: 60, density: {corridor_width: 2.5}}
start: [1, 0]
goal: [59, 0]
clear_radius: 2
border_margin: 0.5
