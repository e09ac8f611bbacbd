format: canopy_world
dim: 3
bounds: {lower: [0, -5, 0], upper: [20, 5, 4]}
start: [1, 0, 1]
goal: [19, 0, 1]
seed: 12
trees:
  - [5, 1, 0.2]
  - [12, -2, 0.35]
boxes:
  - {lower: [8, -1, 0], upper: [9, 1, 2]}
regions:
  - x_min: 0
    x_max: 10
    stats: {trees: 1, area: 100, density: 0.01, mean_radius: 0.2, mean_free_path: 250, corridor_width: .inf}
  - x_min: 10
    x_max: 20
    stats: {trees: 1, area: 100, density: 0.01, mean_radius: 0.35, mean_free_path: 142.857, corridor_width: .inf}
generator: |
  generator: forest
  dim: 3
