# The default 3D mission of `canopy fly` (chosen for a 3D world or map when no --mission is
# given) and of `canopy bench forest-mission --dim 3` (fields: include/canopy/sim/mission_file.hpp).
description: "adaptive dispersion through a 3D forest (6 m height band), deterministic work timing"
planner: adaptive
lattices: [../lattices/forest3d_v3.yaml]
replan_period: 0.3
budget_ms: 150
timing: work
ms_per_check: 1.0e-4
robot_radius: 0.25
# The window covers the whole height band wherever the robot is (clipped to the map).
window_size: [16, 16, 12]
local_goal_margin: 1.5
local_goal_tolerance: 1.0
goal_tolerance: 1.0
objective: target
cruise_fraction: 0.98
braking_target: true
shot_radius: 10
unfinished_penalty: 1.0
stop_at_goal: false
progress_window: 2.0
progress_min: 1.0
global: {resolution: 0.25, algorithm: astar, replan_period: 1.0, switch_margin: 1.0}
sensor: {range: 10, rays_3d: 20000}
# 0.2 m cells: a 16 x 16 x 6 m window is 192 000 cells, rebuilt (inflated, clearance field) every cycle.
map_resolution: 0.2
max_time: 120
stuck_time: 20
