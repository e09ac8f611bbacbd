dim: 2
order: 3
vmax: 5
amax: 3
jmax: 20
rho: 10
max_duration: 8.5
pmax: 4
tiled: true
dispersion: symmetric
samples: 12000
seed: 1
edge_factor: 2.5
max_vertices: 1000
family: [50, 100, 200, 500, 1000]
description: "jerk-limited"
