# A forest mission world as cluttered as the authors' forest map in its second half:
# sparse first (average corridor width 8.13 m, as in the corridor-calibrated forest), then
# trunks like those of ../shared/data/reference/trees_dispersion_0.6.yaml, measured with
# `canopy world info` (docs/results.md, "The authors' forest map, measured"): radius 1.0 m,
# 0.090 trees/m^2, no two trunk surfaces closer than 0.67 m (here 0.7 m), nearest-neighbour
# surface gaps median 0.99 m (here 0.85-0.95 m), covered fraction 0.27 (here 0.28 at 0.05 m).
#   canopy world generate data/worlds/forest_authors_clutter.yaml -o clutter.yaml
#   canopy bench forest-mission --world data/worlds/forest_authors_clutter.yaml -o out   (seed replaced per run)
generator: forest
dim: 2
bounds: {lower: [0, 0], upper: [100, 20]}
seed: 1
placement: hard_core
min_gap: 0.7           # smallest surface gap between trunks (m)
radius: {mean: 1.0, stddev: 0, min: 1.0, max: 1.0}
regions:
  - {x_min: 0, x_max: 50, density: {corridor_width: 8.13}}
  - {x_min: 50, x_max: 100, density: {trees_per_m2: 0.09}}
start: [2, 10]
goal: [98, 10]
clear_radius: 2        # no trunk within 2 m of start or goal (surface distance)
