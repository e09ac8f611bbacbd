#pragma once
/// @file The planner interface (after OMPL's split of problem and planner): a request holds
/// the map, the start, the goal region and the budget; `plan(request)` returns a status, a
/// trajectory, its cost and statistics. A planner holds an immutable model (a lattice graph
/// or a primitive set) and a reusable workspace, so repeated queries allocate almost nothing.
/// One planner object serves one query at a time; use one per thread.
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "canopy/core/state.hpp"
#include "canopy/core/trajectory.hpp"
#include "canopy/map/inflate.hpp"
#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

enum class PlanStatus : std::uint8_t {
  solved,
  budget_exhausted,
  no_path,
  invalid_start,
  invalid_goal,
  invalid_request,
  cancelled,
};
/// "solved", "budget_exhausted", "no_path", "invalid_start", "invalid_goal",
/// "invalid_request", "cancelled".
const char* to_string(PlanStatus s);

/// The goal: a ball of radius `tolerance` around `position` (Euclidean), optionally also
/// |v - velocity| <= velocity_tolerance (per axis), optionally ending exactly in
/// `exact_final` through one more (collision-checked) BVP segment.
struct GoalRegion {
  VecX position;
  double tolerance = 1.0;
  std::optional<double> velocity_tolerance;
  VecX velocity;  ///< target velocity for velocity_tolerance (zero when empty)
  std::optional<State> exact_final;
};

/// Limits on one search. Whichever runs out first stops it with budget_exhausted.
/// Weights of the deterministic work measure, in collision-check equivalents: a query's work
/// is checks * per_check + online BVPs * per_online_bvp + generated states * per_generated.
/// The default counts point queries only; a replanning loop that derives planning time from
/// work should also weigh the online BVPs and the generated states (MissionConfig does), or
/// a planner that spends its time elsewhere than in collision checks looks free.
struct WorkCost {
  double per_check = 1.0;
  double per_online_bvp = 0.0;
  double per_generated = 0.0;
};

struct Budget {
  double wall_ms = kInf;  ///< wall-clock deadline from the start of plan()
  /// Deterministic work budget in collision-check equivalents (see WorkCost); with the
  /// default weights, point queries.
  std::uint64_t collision_checks = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t expansions = std::numeric_limits<std::uint64_t>::max();
  WorkCost work_cost;
};

struct PlanRequest {
  const OccupancyGrid* map = nullptr;  ///< inflated by the robot radius; not owned
  /// Optional ClearanceField built from exactly *map* (not owned). With it, edges are
  /// collision-checked by sphere tracing: the same guarantee with far fewer point queries.
  const ClearanceField* clearance = nullptr;
  State start;
  GoalRegion goal;
  Budget budget;
  const std::atomic<bool>* cancel = nullptr;  ///< set from another thread to stop the query
};

struct PlanStats {
  std::uint64_t expansions = 0;        ///< states popped and expanded
  std::uint64_t generated = 0;         ///< successor states generated
  std::uint64_t collision_checks = 0;  ///< point queries against the map
  std::uint64_t online_bvps = 0;       ///< BVPs solved during the query
  double time_ms = 0;                  ///< wall-clock time of plan()
  std::size_t peak_workspace = 0;      ///< largest number of states held (open + closed)
};

/// The work of a query under the weights `w` (collision-check equivalents).
inline double work_units(const PlanStats& s, const WorkCost& w) {
  return static_cast<double>(s.collision_checks) * w.per_check + static_cast<double>(s.online_bvps) * w.per_online_bvp +
         static_cast<double>(s.generated) * w.per_generated;
}

struct PlanResult {
  PlanStatus status = PlanStatus::invalid_request;
  Trajectory trajectory;  ///< empty unless solved
  double cost = kInf;     ///< rho * T + effort (cost units); inf unless solved
  double epsilon = 1.0;   ///< heuristic inflation used (1 = optimal A*)
  PlanStats stats;
  std::string message;    ///< why it stopped, for people
  bool solved() const { return status == PlanStatus::solved; }
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual PlanResult plan(const PlanRequest& request) = 0;
  virtual std::string name() const = 0;
  /// Dynamics (d, q, limits) the plans respect.
  virtual const Dynamics& dynamics() const = 0;
  /// Time weight of the plans' cost.
  virtual double rho() const = 0;
};

}  // namespace canopy
