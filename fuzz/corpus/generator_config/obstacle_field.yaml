generator: obstacle_field
dim: 3
bounds: {lower: [0, 0, 0], upper: [20, 20, 6]}
seed: 2
shape: boxes
count: 30
size: {min: 0.5, max: 2}
min_spacing: 1
full_height: false
start: [1, 1, 1]
goal: [19, 19, 1]
clear_radius: 1.5
