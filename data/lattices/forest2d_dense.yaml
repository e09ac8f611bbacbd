# dense 2D forest family: forest2d (q = 3, pmax 4 m, vmax 5 m/s, amax 3 m/s^2, rho 10) with twice the
# samples and members up to 1600 vertices. Builds in about a minute, 1.8 GB of memory, a 510 MB file.
# With this build (seed 1) the adaptive planner beats the input-sampling baseline in the forest
# mission; a build at another seed need not (docs/results.md, "Experiments: forest mission").
# canopy lattice build data/lattices/forest2d_dense.yaml -o forest2d_dense.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "dense 2D forest lattice: forest2d at 16000 samples, members 25 to 1600 vertices"
dim: 2
order: 3
vmax: 5
amax: 3
rho: 10
max_duration: 20
pmax: 4
tiled: true
dispersion: both_ways
samples: 16000
seed: 1
edge_factor: 2
max_vertices: 1600
family: [25, 50, 100, 200, 400, 800, 1600]
