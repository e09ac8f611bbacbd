dim: 3
order: 2
vmax: 2
amax: 1.5
rho: 100
pmax: 1.5
tiled: false
dispersion: to_graph
samples: 500
seed: 0
max_vertices: 20
family: [5, 10, 20]
store_polynomials: false
