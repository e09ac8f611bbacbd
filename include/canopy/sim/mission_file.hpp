#pragma once
/// @file Mission files (YAML, docs/formats.md "Mission logs" lists the outputs; the fields
/// are documented in data/missions/default.yaml): which planner flies, with which lattice
/// families, and every parameter of the replanning loop, the sensor and the simulation.
///
///   planner: adaptive            # adaptive | lattice | input-sampling
///   lattices: [../lattices/forest2d.yaml]  # build configs (built once, cached) or lattice files;
///                                # relative to the mission file; adaptive uses all (one family each)
///   vertices: 0                  # lattice planner: member size (0: the lattice's default member)
///   replan_period: 0.25          # s
///   budget_ms: 100
///   timing: work                 # work | wall
///   ms_per_check: 1.0e-4
///   checks_per_bvp: 70           # work timing: an online BVP costs this many checks
///   checks_per_generated: 6      # work timing: a generated search state costs this many
///   robot_radius: 0.25
///   window_size: [20, 20]
///   local_goal_margin: 1.5
///   local_goal_tolerance: 1.0
///   goal_tolerance: 1.0
///   global: {resolution: 0.25, algorithm: jps, replan_period: 1.0}
///   sensor: {range: 10}
///   map_resolution: 0.1
///   max_time: 120
///   stuck_time: 20
///   adaptive: {window: 3, overrun_count: 2, failure_count: 2, easy_margin: 0.3, easy_block: 12,
///              memory: 12, speedup_streak: 10}
///   input_sampling: {u_max: 2, levels: 1, dt: 1.0}
///   lazy: true                   # lazy collision checking in the lattice planners (default: theirs)
///
/// Every key is optional (defaults as above); unknown keys are rejected.
#include <string>
#include <vector>

#include "canopy/adaptive/policy.hpp"
#include "canopy/sim/simulator.hpp"

namespace canopy {

struct MissionFile {
  std::string planner = "adaptive";
  std::vector<std::string> lattices;  ///< resolved paths
  std::size_t vertices = 0;
  SimConfig sim;
  AdaptiveParams adaptive;
  double is_u_max = 2.0;
  int is_levels = 1;
  double is_dt = 1.0;
  int lazy = -1;  ///< -1: the lattice planner's default; 0 eager; 1 lazy
  std::string source;
};

/// Reads a mission file; FormatError "file: field: problem" on anything malformed.
MissionFile read_mission_file(const std::string& path);
/// From YAML text; relative lattice paths resolve against `base_dir`.
MissionFile parse_mission_file(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace canopy
