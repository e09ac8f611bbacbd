# default 2D forest lattice: q = 3, pmax 4 m, vmax 5 m/s, amax 3 m/s^2, rho 50, tiled, both_ways
# canopy lattice build data/lattices/forest2d.yaml -o forest2d.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "default 2D forest lattice: q = 3, pmax 4 m, vmax 5 m/s, amax 3 m/s^2, rho 50, tiled, both_ways, cruise seeds, reduced control set"
dim: 2
order: 3
vmax: 5
amax: 3
rho: 50            # time weight (was 10): at 10 the effort of swerving at speed outweighs slowing down, and
                   # the receding horizon turned that into stops before single trunks (docs/results.md)
max_duration: 20
pmax: 4
tiled: true
dispersion: both_ways
samples: 8000
seed: 1
edge_factor: 2
max_vertices: 400
family: [50, 100, 200, 400]
# Seed states (docs/formats.md "seeds"): zero-acceleration cruise states at two speeds and at 0.98
# of the box edge along 16 headings, so plans can fly straight at cruise speed and slow down; the
# greedy fill continues from them. Control-set reduction: an edge two kept edges replace within 1.6x of its cost is
# dropped (mean out-degree of the 400-vertex member about 1150 -> 230 for forest2d).
seeds:
  cruise: {speeds: [2, 3.5], fractions: [0.98], headings: 16}
control_set_delta: 0.6
