# A random obstacle field like the paper's Figure 2 planning benchmark (one of its random maps
# "with the same number, size and spacing of obstacles": change the seed for the next one).
generator: obstacle_field
dim: 2
bounds: {lower: [0, 0], upper: [60, 60]}
seed: 1
shape: boxes
count: 40
size: {min: 2, max: 5}  # square side (m)
min_spacing: 2.0        # between bounding circles (m)
start: [5, 10]
goal: [55, 50]
clear_radius: 3
