#pragma once
/// @file Admissible heuristics, the goal-region test and the request checks shared by the
/// lattice planner and the input-sampling baseline.
#include <chrono>
#include <optional>
#include <string>

#include "canopy/search/planner.hpp"

namespace canopy {

enum class HeuristicKind : std::uint8_t {
  /// rho * max(0, |dp|_inf - tol) / vmax: time to cover the per-axis distance at full speed.
  distance,
  /// rho * max_i T_i, T_i the least time to cover max(0, |dp_i| - tol) along axis i from the
  /// state's velocity with |v| <= vmax and |a| <= amax (never below `distance`).
  min_time,
};
const char* to_string(HeuristicKind k);
/// "distance" | "min_time"; throws InvalidArgument otherwise.
HeuristicKind parse_heuristic_kind(const std::string& s);

/// Least time to travel a distance D >= 0 along one axis starting at speed v0 (towards the
/// target; |v0| <= vmax) with |v| <= vmax and |a| <= amax, any final speed. amax may be +inf.
double min_time_to_cover(double D, double v0, double vmax, double amax);

/// Lower bound on the cost (rho * T + effort) from `s` to any state of the goal region.
/// Admissible because every trajectory into the ball of radius tol moves each axis i at least
/// max(0, |dp_i| - tol) under per-axis limits, and effort is non-negative.
double heuristic_cost(HeuristicKind kind, const State& s, const GoalRegion& goal, const Limits& limits, double rho);

/// Euclidean |p - goal| <= tolerance and, when set, |v_i - goal v_i| <= velocity_tolerance.
bool in_goal_region(const State& s, const GoalRegion& goal);

/// Checks a request against the dynamics of a planner (map present, dimensions, finite
/// values, start within limits and inside free map space, goal inside the map and free,
/// positive tolerance). Counts the point queries in `checks`. Returns the failing status with
/// a message, or nullopt when the request can be searched.
std::optional<std::pair<PlanStatus, std::string>> check_request(const PlanRequest& r, const Dynamics& dyn,
                                                                 std::uint64_t& checks);

/// Milliseconds since t0 (steady clock).
double elapsed_ms(std::chrono::steady_clock::time_point t0);

/// Ends a query: sets status, message and time; a result that is not solved carries no
/// trajectory and an infinite cost (never an empty plan that looks like success).
PlanResult& finish_result(PlanResult& r, PlanStatus s, std::string message, std::chrono::steady_clock::time_point t0);

}  // namespace canopy
