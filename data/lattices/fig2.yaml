# Figure 2 of the paper: vmax 7 m/s, amax 4 m/s^2, five members
# canopy lattice build data/lattices/fig2.yaml -o fig2.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "Figure 2 of the paper: vmax 7 m/s, amax 4 m/s^2, five members"
dim: 2
order: 3
vmax: 7
amax: 4
rho: 10
max_duration: 20
pmax: 4
tiled: true
dispersion: both_ways
samples: 1600
seed: 2
edge_factor: 2
max_vertices: 160
family: [10, 20, 40, 80, 160]
