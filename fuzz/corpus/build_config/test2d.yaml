# Small 2D jerk-input (q = 3) lattice for the tests of every module above `lattice`:
# builds in about a second. canopy lattice build data/lattices/test2d.yaml -o test2d.lattice
description: "small tiled 2D test lattice (q = 3), family of four members"
dim: 2
order: 3
vmax: 3
amax: 3
rho: 10
max_duration: 20
pmax: 2
tiled: true
dispersion: both_ways
samples: 1000
seed: 7
edge_factor: 2
max_vertices: 64
family: [8, 16, 32, 64]
