# An open world: no trees, 104 m x 20 m, start (2, 10), goal (102, 10). The flight-quality
# benchmark of docs/results.md (straight flight, arrival): canopy fly data/worlds/open_104x20.yaml -o OUT
# canopy world (docs/formats.md)
format: canopy_world
dim: 2
bounds:
  lower: [0, 0]
  upper: [104, 20]
start: [2, 10]
goal: [102, 10]
seed: 1
trees:  # [x, y, radius]
  []
boxes: []
regions:  # measured by the generator
  - {x_min: 0, x_max: 104, trees: 0, area: 2080, density: 0, mean_radius: 0, mean_free_path: .inf, corridor_width: .inf}
stats: {trees: 0, area: 2080, density: 0, mean_radius: 0, mean_free_path: .inf, corridor_width: .inf}  # whole world, informative (not read back)
generator: |
  generator: forest
  dim: 2
  bounds: {lower: [0, 0], upper: [104, 20]}
  seed: 1
  placement: poisson
  min_gap: 0.5
  jitter: 0.8
  radius: {mean: 0.2, stddev: 0.05, min: 0.1, max: 0.4}
  density: {trees_per_m2: 1e-07}
  start: [2, 10]
  goal: [102, 10]
  clear_radius: 2
  border_margin: 0
