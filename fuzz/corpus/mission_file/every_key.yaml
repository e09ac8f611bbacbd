description: every key of a mission file
planner: lattice
lattices: [a.lattice, /abs/b.yaml]
vertices: 40
replan_period: 0.5
budget_ms: 200
timing: wall
ms_per_check: 2.0e-4
robot_radius: 0.2
window_size: [16, 16, 8]
local_goal_margin: 1.0
local_goal_tolerance: 0.5
goal_tolerance: 0.8
global: {resolution: 0.5, algorithm: astar, replan_period: 2.0}
sensor: {range: 8, rays_3d: 64}
map_resolution: 0.2
max_time: 60
stuck_time: 10
progress_distance: 0.3
adaptive: {window: 4, overrun_count: 2, failure_count: 3, easy_margin: 0.25, easy_block: 8, memory: 10, speedup_streak: 6}
input_sampling: {u_max: 1.5, levels: 2, dt: 0.5}
lazy: false
