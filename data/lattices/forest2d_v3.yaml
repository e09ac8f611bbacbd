# slower family for the adaptive planner: vmax 3 m/s, amax 1.8 m/s^2 (amax scaled with vmax: same braking time 5/3 s as forest2d)
# canopy lattice build data/lattices/forest2d_v3.yaml -o forest2d_v3.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "slower family for the adaptive planner: vmax 3 m/s, amax 1.8 m/s^2 (amax scaled with vmax: same braking time 5/3 s as forest2d)"
dim: 2
order: 3
vmax: 3
amax: 1.8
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
