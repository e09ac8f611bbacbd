# The default forest mission world: the paper's sparse-to-dense forest along x.
# Average corridor width (mean over trees of centre distance to the nearest tree minus both
# radii) 8.13 m in the first half, 1.91 m in the second, met by bisection on the tree count
# with the seed fixed.   canopy world generate data/worlds/forest_sparse_to_dense.yaml -o forest.yaml
generator: forest
dim: 2
bounds: {lower: [0, 0], upper: [150, 30]}
seed: 1
placement: hard_core
min_gap: 0.8           # no two trunks closer than this (surface to surface, m)
radius: {mean: 0.2, stddev: 0.05, min: 0.1, max: 0.4}
regions:
  - {x_min: 0, x_max: 75, density: {corridor_width: 8.13}}
  - {x_min: 75, x_max: 150, density: {corridor_width: 1.91}}
start: [3, 15]
goal: [147, 15]
clear_radius: 3        # no trunk within 3 m of start or goal
border_margin: 0
