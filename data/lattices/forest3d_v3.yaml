# 3D forest lattice sized for a ~6 m height band: q = 3, vmax 3 m/s, amax 2 m/s^2, pmax 1.5 m
# (3 m tiles: two fit between floor and ceiling), rho 50, tiled, both_ways, cruise seeds along the
# 26 headings of {-1, 0, 1}^3, reduced control set.
# canopy lattice build data/lattices/forest3d_v3.yaml -o forest3d_v3.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "3D forest lattice for a 6 m band: q = 3, vmax 3 m/s, amax 2 m/s^2, pmax 1.5 m, rho 50, tiled, both_ways, 26 cruise seeds, reduced control set"
dim: 3
order: 3
vmax: 3
amax: 2
rho: 50            # time weight (was 10, as the 2D families were): at 10 the robot braked to a near stop
                   # before trunks and crowns, and the 3D suites took 1.1-1.3x the baseline's time; at 50
                   # 0.83-0.85x its old times, at parity (docs/results.md, "2026-12-25"). The slower
                   # forest3d_v1.5 family keeps rho 10: at 50 it was stuck at rest in 2 of 40 forests.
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
