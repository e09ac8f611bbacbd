planner: input-sampling
lattices: [../lattices/forest2d.yaml]
budget_ms: 50
replan_period: 0.1
input_sampling: {u_max: 2, levels: 1, dt: 1.0}
