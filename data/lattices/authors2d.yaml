# the authors' flight setting: 1000 dense samples, 750 vertices (limits of forest2d)
# canopy lattice build data/lattices/authors2d.yaml -o authors2d.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "the authors' flight setting: 1000 dense samples, 750 vertices (limits of forest2d)"
dim: 2
order: 3
vmax: 5
amax: 3
rho: 10
max_duration: 20
pmax: 4
tiled: true
dispersion: both_ways
samples: 1000
seed: 1
edge_factor: 2
max_vertices: 750
family: [50, 100, 200, 400, 750]
