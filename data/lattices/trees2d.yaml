# dense-clutter 2D lattice: q = 3, vmax 2 m/s, amax 1.2 m/s^2, pmax 2 m (4 m tiles), rho 50
# For maps whose gaps are about a metre once inflated, like the authors' forest map
# (trees_dispersion_0.6.yaml at robot radius 0.3): the fast forest2d family (vmax 5, 8 m tiles)
# cannot thread them (docs/results.md, "Plans on the authors' maps").
# canopy lattice build data/lattices/trees2d.yaml -o trees2d.lattice   (docs/formats.md, "Lattice build config (YAML)")
description: "dense-clutter 2D lattice: q = 3, vmax 2 m/s, amax 1.2 m/s^2, pmax 2 m (4 m tiles), rho 50, cruise seeds, reduced control set"
dim: 2
order: 3
vmax: 2
amax: 1.2
rho: 50            # time weight (was 10): at 10 the effort of swerving at speed outweighs slowing down, and
                   # the receding horizon turned that into stops before single trunks (docs/results.md)
max_duration: 20
pmax: 2
tiled: true
dispersion: both_ways
samples: 8000
seed: 1
edge_factor: 2
max_vertices: 400
family: [50, 100, 200, 400]
default_member: 400   # canopy plan's member: since the seeds and the reduction, 200 no longer crosses the authors' map (docs/results.md)
# Seed states (docs/formats.md "seeds"): zero-acceleration cruise states at two speeds and at 0.98
# of the box edge along 16 headings, so plans can fly straight at cruise speed and slow down; the
# greedy fill continues from them. Control-set reduction: an edge two kept edges replace within 1.6x of its cost is
# dropped (mean out-degree of the 400-vertex member about 1150 -> 230 for forest2d).
seeds:
  cruise: {speeds: [0.8, 1.4], fractions: [0.98], headings: 16}
control_set_delta: 0.6
