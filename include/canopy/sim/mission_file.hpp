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
///   ms_per_check: 1.0e-4         # work model (search/planner.hpp WorkModel): one point query [ms]
///   checks_per_bvp: 70           # work timing: an online BVP costs this many checks
///   checks_per_generated: 6      # work timing: a generated search state costs this many
///   checks_per_bound: 1          # work timing: a lower-bound test of a start candidate
///   robot_radius: 0.25
///   window_size: [20, 20]
///   local_goal_margin: 1.5
///   retreat_distance: 3          # back up along the flown path after a standstill (default 0: off)
///   retreat_after: 4             # ... of this many replans at rest without a plan
///   detour_ratio: 2              # a plan this many times longer than its way (+ 2 m) is a detour (default 0: off)
///   detour_streak: 3             # ... this many in a row send FlightEvent::detour
///   local_goal_tolerance: 1.0
///   goal_tolerance: 1.0
///   global: {resolution: 0.1, algorithm: jps, replan_period: 1.0, clearance_cost: 1, clearance_distance: 0.5}
///   sensor: {range: 10}
///   map_resolution: 0.1
///   max_time: 120
///   stuck_time: 20
///   adaptive: {window: 3, overrun_count: 2, failure_count: 2, easy_margin: 0.3, easy_block: 12,
///              memory: 12, speedup_streak: 10, speedup_progress: 0}
///   target_offsets: []           # target objective: final alternatives sideways of the target [m]
///   input_sampling: {u_max: 2, levels: 1, dt: 1.0}   # the baseline (u_max capped at amax / dt)
///   lazy: true                   # lazy collision checking in the lattice planners (default: theirs)
///   epsilon: 1.0                 # weighted A* of every planner (lattice planners and the baseline)
///   root_primitives: false       # lattice planners: a moving start also expands into the
///                                # baseline's primitives (input_sampling's grid; measured, off)
///
/// Every key is optional (defaults as above); unknown keys are rejected.
#include <string>
#include <vector>

#include "canopy/adaptive/policy.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/sim/simulator.hpp"

namespace canopy {

enum class PlannerKind : std::uint8_t { adaptive, lattice, input_sampling };
/// "adaptive" | "lattice" | "input-sampling".
const char* to_string(PlannerKind k);
/// Throws InvalidArgument for anything but the three names.
PlannerKind parse_planner_kind(const std::string& s);

/// Collision checking of every planner of a spec (the lattice planners and the baseline): their
/// default (eager), or forced.
enum class CheckMode : std::uint8_t { planner_default, eager, lazy };

/// Which planner flies and how it is built (canopy::make_planner in experiments/factory.hpp
/// turns it into a planner; the CLI, the Python module and the ROS node all go through it).
struct PlannerSpec {
  PlannerKind kind = PlannerKind::adaptive;
  std::vector<std::string> lattices;  ///< resolved paths: build configs or lattice files, one family each
  std::size_t vertices = 0;           ///< lattice planner: member size (0: the lattice's default member)
  AdaptiveParams adaptive;
  BaselineSpec baseline;              ///< the input-sampling planner (limits and rho from the first lattice)
  CheckMode check = CheckMode::planner_default;
  /// Weighted A* (f = g + epsilon h) of every planner of the spec, the lattice planners and the
  /// baseline alike (>= 1; 1 is optimal).
  double epsilon = 1.0;
  /// Lattice planners build the free-space cost-to-go table of each graph (search/cost_to_go.hpp)
  /// and use it for ball goals (not for target objectives, whose shots it cannot bound).
  bool cost_to_go = false;
  /// Lattice planners: the lattice fixed in the world, not anchored at each start
  /// (LatticePlannerOptions::world_anchor).
  bool world_anchor = false;
  /// Lattice planners: a moving start also expands into the baseline's primitives (`baseline`'s
  /// grid; LatticePlannerOptions::root_primitives).
  bool root_primitives = false;
};

struct MissionFile {
  PlannerSpec planner;
  SimConfig sim;
  std::string description;
  std::string source;
};

/// Reads a mission file; FormatError "file: field: problem" on anything malformed.
MissionFile read_mission_file(const std::string& path);
/// From YAML text; relative lattice paths resolve against `base_dir`.
MissionFile parse_mission_file(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace canopy
