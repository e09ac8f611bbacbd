# The built-in corridor-calibrated world of `canopy bench forest-mission` (corridor_forest() in
# include/canopy/experiments/suites.hpp) as a generator config: 100 x 20 m, Poisson trunks
# (radius ~N(0.2, 0.05) in [0.1, 0.4] m), average corridor 8.13 m in the first half and 1.91 m
# in the second, no trunk within 2 m of the start or the goal. `canopy fly
# data/worlds/forest_corridor.yaml --seed N` flies the suite's forest N.
generator: forest
dim: 2
bounds: {lower: [0, 0], upper: [100, 20]}
seed: 1
regions:
  - {x_min: 0, x_max: 50, density: {corridor_width: 8.13}}
  - {x_min: 50, x_max: 100, density: {corridor_width: 1.91}}
start: [2, 10]
goal: [98, 10]
clear_radius: 2
