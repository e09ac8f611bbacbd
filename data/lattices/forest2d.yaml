# default 2D forest lattice: q = 3, pmax 4 m, vmax 5 m/s, amax 3 m/s^2, rho 10, tiled, both_ways
# canopy lattice build data/lattices/forest2d.yaml -o forest2d.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "default 2D forest lattice: q = 3, pmax 4 m, vmax 5 m/s, amax 3 m/s^2, rho 10, tiled, both_ways"
dim: 2
order: 3
vmax: 5
amax: 3
rho: 10
max_duration: 20
pmax: 4
tiled: true
dispersion: both_ways
samples: 8000
seed: 1
edge_factor: 2
max_vertices: 400
family: [25, 50, 100, 200, 400]
