# The default 3D forest (canopy fly / bench forest-mission --dim 3): 60 m x 20 m with a 6 m
# height band between the floor (z = 0) and the ceiling (z = 6), both hard limits. Trunks of
# varied radius and height (tops between 2.5 m and 7 m: the short ones can be overflown), crowns
# on most of them (spheres around the top: the upper layer is cluttered, so flying low under
# them or around them matters), and fallen logs on the floor (flown over). Start and goal at
# 2 m, clear of everything within 2 m.
generator: forest
dim: 3
bounds: {lower: [0, 0, 0], upper: [60, 20, 6]}
seed: 1
placement: jittered_grid
jitter: 0.8
radius: {mean: 0.25, stddev: 0.05, min: 0.15, max: 0.4}
density: {corridor_width: 2.6}
trunk_height: {min: 2.0, max: 7}
crowns: {fraction: 0.6, radius: {mean: 1.1, stddev: 0.3, min: 0.6, max: 1.6}}
logs: {per_m2: 0.012, length: {min: 2, max: 7}, thickness: {min: 0.3, max: 0.6}}
start: [2, 10, 2]
goal: [58, 10, 2]
clear_radius: 2
