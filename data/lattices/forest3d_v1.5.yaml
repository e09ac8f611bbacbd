# The slower 3D forest family (the adaptive planner's fallback in clutter): q = 3, vmax 1.5 m/s,
# amax 1 m/s^2, pmax 1.5 m (3 m tiles, as forest3d_v3), rho 10, tiled, both_ways, cruise seeds
# along the 26 headings of {-1, 0, 1}^3, reduced control set.
# canopy lattice build data/lattices/forest3d_v1.5.yaml -o forest3d_v1.5.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "slower 3D forest lattice: q = 3, vmax 1.5 m/s, amax 1 m/s^2, pmax 1.5 m, rho 10, tiled, both_ways, 26 cruise seeds, reduced control set"
dim: 3
order: 3
vmax: 1.5
amax: 1
rho: 10            # unlike forest3d_v3 (rho 50): at 50 this family was stuck at rest in 2 of the 40
                   # forests of the 3D suites, at 10 in none (docs/results.md, "2026-12-25")
max_duration: 20
pmax: 1.5
tiled: true
dispersion: both_ways
samples: 3000
seed: 1
edge_factor: 2
max_vertices: 150
family: [40, 70, 100, 150]
seeds:
  cruise: {fractions: [0.98], headings: 26}
control_set_delta: 0.6
