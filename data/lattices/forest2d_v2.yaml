# slowest family for the adaptive planner: vmax 2 m/s, amax 1.2 m/s^2 (amax scaled with vmax: same braking time 5/3 s as forest2d)
# canopy lattice build data/lattices/forest2d_v2.yaml -o forest2d_v2.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "slowest family for the adaptive planner: vmax 2 m/s, amax 1.2 m/s^2 (amax scaled with vmax: same braking time 5/3 s as forest2d)"
dim: 2
order: 3
vmax: 2
amax: 1.2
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
