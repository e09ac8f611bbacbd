#pragma once
/// @file The local-global replanning loop (docs/architecture.md, "Mission loop").
///
/// Timeline. Replan cycle k starts at time t_k with the robot on its committed trajectory,
/// which is fixed up to t_c = t_k + period (the plan computed during this cycle can only
/// start when the cycle ends: the planning latency is one period). The cycle plans from the
/// committed state at t_c, towards the local goal, on the local window of the known map
/// (unknown counted as free). If a plan is found in time, its first `period` seconds are
/// committed — but only when that piece and the braking trajectory from its end stay in
/// known-free space (unknown counted as occupied, grown by the robot radius); otherwise the
/// robot keeps following the braking trajectory verified at the previous commit. Known-free
/// space only grows (obstacles are static and the sensor truthful), so the robot never
/// enters a cell that was not known free when it committed to it. The next cycle starts at
/// t_c.
///
/// Speed switches: the period and the budget are scaled by budget_scale = vmax of the
/// planner's first dynamics / vmax of its current dynamics (AdaptiveController's budget
/// rule); a start state outside the current dynamics' limits (after a switch to a slower
/// family) is braked (along the verified braking trajectory) until it is admitted.
#include <cstdint>
#include <string>
#include <vector>

#include "canopy/core/trajectory.hpp"
#include "canopy/map/occupancy_grid.hpp"
#include "canopy/mission/global_planner.hpp"
#include "canopy/search/collision.hpp"
#include "canopy/search/planner.hpp"

namespace canopy {

enum class TimingMode : std::uint8_t {
  work,  ///< planning time = work units x ms_per_check (bit-reproducible runs; default)
  wall,  ///< planning time = measured wall clock
};
const char* to_string(TimingMode m);
/// "work" | "wall"; throws InvalidArgument otherwise.
TimingMode parse_timing_mode(const std::string& s);

/// The goal of a local plan: `ball` = any state within local_goal_tolerance of the local goal
/// (the first version); `target` = a target state there (cruise velocity along the global
/// path, or the arrival state at the mission goal) reached by a final-segment shot, with the
/// ball as a penalised fallback.
enum class LocalObjective : std::uint8_t { ball, target };
const char* to_string(LocalObjective o);
/// "ball" | "target"; throws InvalidArgument otherwise.
LocalObjective parse_local_objective(const std::string& s);

struct MissionConfig {
  double replan_period = 0.25;  ///< [s] at the fastest speed; also the planning latency
  double budget_ms = 100;       ///< planning budget per replan at the fastest speed (<= period)
  TimingMode timing = TimingMode::work;
  /// Work timing: planning time = the query's work under this model (search/planner.hpp).
  WorkModel work;
  double robot_radius = 0.3;    ///< [m]
  VecX window_size;             ///< local window per axis [m]; empty: 20 m on every axis
  double local_goal_margin = 1.5;     ///< local goal at least this far inside the window, except on its sides on the world's edge [m]
  double local_goal_tolerance = 1.0;  ///< goal ball radius of local plans [m]
  double goal_tolerance = 1.0;        ///< mission success radius [m]
  /// What a local plan is asked to reach (docs/architecture.md, "Local objective").
  LocalObjective objective = LocalObjective::target;
  /// Target objective: the cruise speed at the local goal, as a fraction of the fastest speed
  /// the planner's per-axis limits allow along the global path there. Just below 1: a target
  /// exactly at vmax can only be reached by a primitive that never exceeds it on the way, so the
  /// BVP from a slower state degenerates (the longest duration, a backward dip).
  double cruise_fraction = 0.98;
  /// Target objective: further final states at these sideways offsets [m] (each +-, across the
  /// target's direction; in 3D along two axes), same velocity, tried by any state whose shot to
  /// the target is blocked (GoalRegion::final_alternatives). Offsets beyond the goal tolerance
  /// are skipped. Empty: the target alone.
  std::vector<double> target_offsets;
  /// Target objective: cap the cruise speed at the local goal so that braking from it along the
  /// path stays clear of the known obstacles in the window.
  bool braking_target = true;
  /// Target objective: final-segment shots are tried from states within this of the target [m].
  double shot_radius = 10.0;
  /// Target objective: a plan may also end in the goal ball without reaching the target, at
  /// this many seconds of the planner's time weight (rho x s) plus the missing segment's cost.
  double unfinished_penalty = 1.0;
  /// Plan consistency: > 0 keeps the last committed plan's unflown rest (extended by one final
  /// segment to the current target when that moved) instead of the new plan unless the new
  /// plan's cost is below (1 - plan_hysteresis) x the kept one's. The kept plan must start at
  /// the planning start, stay free on the planning map, reach the target (target objective) or
  /// the goal ball (ball objective), and come from the same limits. Its check is charged as
  /// planning work. 0: every replan flies its new plan.
  double plan_hysteresis = 0.0;
  /// The robot must come to rest in the goal ball (success needs |v| <= stop_speed there);
  /// otherwise it may pass through it at a speed whose braking trajectory stays known-free.
  bool stop_at_goal = false;
  /// Give the planners the forbidden map (the obstacle-aware distance-field heuristic).
  bool obstacle_heuristic = true;
  /// No progress: when the remaining global-path length has not shrunk by progress_min [m]
  /// over progress_window [s] (at the fastest speed; scaled like the period), the planner gets
  /// FlightEvent::no_progress (an adaptive planner then slows down or densifies).
  double progress_window = 2.0;
  double progress_min = 1.0;
  double stop_speed = 0.1;  ///< [m/s]
  /// Recovery from a standstill: after retreat_after consecutive replans that leave the robot
  /// at rest without a committed plan (no plan, or an unsafe one: the same query again and
  /// again, since nothing moves), the robot backs up along the path it flew, up to
  /// retreat_distance [m], by one straight rest-to-rest move within the planner's limits that
  /// is free on the safety map (unknown counted occupied). It becomes the braking trajectory
  /// the loop follows until a new plan is committed. 0: no retreat.
  double retreat_distance = 0.0;
  int retreat_after = 4;
  /// Plan quality: a committed plan whose path is longer than detour_ratio x the way to its
  /// local goal along the global path (at least the straight distance) plus 2 m is a detour;
  /// detour_streak of them in a row send the planner FlightEvent::detour (an adaptive planner
  /// moves to a slower or denser member: a graph too coarse for the gaps ahead finds only long
  /// ways round, while one long plan at speed is often the cheaper way). 0: never.
  double detour_ratio = 0.0;
  int detour_streak = 3;
  GlobalPlannerOptions global;
  CollisionOptions collision;
  /// Throws InvalidArgument naming the bad field.
  void validate(int dim) const;
};

/// What a replan cycle did with its plan.
enum class ReplanEvent : std::uint8_t {
  committed,          ///< the plan's first period was committed
  no_plan,            ///< the planner found no plan (status says why)
  over_budget,        ///< solved, but after its planning budget: a timeout, not used
  late_plan,          ///< solved after the plan should have started (beyond the period): not used
  unsafe_commit,      ///< the first period or its braking trajectory leaves known-free space
  bad_start,          ///< the plan does not start at the planning start state (a defect)
  brake_to_limits,    ///< the start is outside the current family's limits: braking, no plan asked
};
/// "plan", "no plan", "over budget", "late plan", "unsafe commit", "bad start", "brake to limits".
const char* to_string(ReplanEvent e);
/// The event is a timeout: the plan was not available within its budget (over budget, late,
/// or the search stopped on its budget).
bool is_timeout(ReplanEvent e, PlanStatus status);

/// What happened in one replan cycle.
struct ReplanRecord {
  std::uint64_t index = 0;
  double time = 0;         ///< t_k [s]
  double plan_start = 0;   ///< t_c: when the plan starts [s]
  State state;             ///< robot state at t_k
  State start;             ///< planning start state (at t_c)
  VecX local_goal;
  bool local_goal_is_mission_goal = false;
  VecX target_velocity;    ///< of the target state (target objective; empty otherwise)
  PlanStatus status = PlanStatus::invalid_request;
  bool planned = false;    ///< the planner was called (not braking to new limits)
  bool committed = false;  ///< the new plan was committed (else: braking trajectory)
  ReplanEvent event = ReplanEvent::no_plan;
  std::string message;     ///< the planner's message when no plan was found
  double planning_ms = 0;  ///< planning time (wall or work-derived)
  double wall_ms = 0;      ///< measured wall time of plan()
  double budget_ms = 0;
  std::uint64_t collision_checks = 0;  ///< by the planner
  std::uint64_t expansions = 0;
  std::uint64_t online_bvps = 0;  ///< by the planner (start connections, exact final segments)
  std::uint64_t generated = 0;    ///< successor states generated by the planner
  std::uint64_t bound_tests = 0;  ///< start-candidate bound tests (lattice planners)
  std::uint64_t field_cells = 0;  ///< cells of the obstacle-aware heuristic's field
  std::uint32_t plan_graph_edges = 0;  ///< graph edges in the plan (PlanStats::plan_graph_edges)
  bool full_graph = false;  ///< the lattice planner searched its member's full edge set too (PlanStats::full_graph)
  double vmax = 0, amax = 0;  ///< limits of the planner's dynamics for this plan
  double period = 0;          ///< committed duration [s]
  bool global_replanned = false;
  double global_length = kInf;  ///< remaining length of the global path from the robot [m]
  bool no_progress = false;     ///< FlightEvent::no_progress was sent this cycle
  bool kept_plan = false;       ///< the previous plan was kept over the new one (plan_hysteresis)
  bool retreat = false;         ///< the robot started a retreat along its flown path (retreat_distance)
  bool detour = false;          ///< the committed plan is a detour (detour_ratio)
  bool detour_event = false;    ///< ... the detour_streak-th in a row: FlightEvent::detour was sent
};

class ReplanLoop {
 public:
  /// `planner` must outlive the loop. The robot starts at rest at `start` (held for one
  /// period while the first plan is computed). Throws InvalidArgument on a bad config or a
  /// start/goal of the wrong dimension.
  ReplanLoop(Planner& planner, MissionConfig config, const VecX& start, const VecX& goal);

  /// One replan cycle on the current known map (raw cells; free / occupied / unknown).
  ReplanRecord replan(const OccupancyGrid& known);

  double now() const { return now_; }
  /// The flown and committed trajectory from t = 0 (up to committed_until()).
  const Trajectory& trajectory() const { return past_; }
  double committed_until() const { return t_c_; }
  /// Robot state at time t (clamped to the committed part).
  State state_at(double t) const { return past_.state_at(t, order_); }
  const VecX& goal() const { return goal_; }
  const GlobalPath& global_path() const { return global_; }
  const MissionConfig& config() const { return cfg_; }
  /// Braking limits (the planner's limits at construction: the robot's fastest family).
  const Limits& brake_limits() const { return brake_; }
  /// The verified braking trajectory from committed_until() on.
  const Trajectory& safe_tail() const { return tail_; }
  /// Remainder of the last committed plan beyond committed_until() (not yet committed).
  const Trajectory& intent() const { return intent_; }
  /// Current scale of period and budget.
  double budget_scale() const;

 private:
  void commit(const Trajectory& piece, const Trajectory& tail);
  /// plan_hysteresis: replaces `res`'s plan by the intent (extended to the target) when that is
  /// still valid and the new plan is not clearly cheaper; charges the check to res.stats.
  void keep_previous_plan(const PlanRequest& req, const OccupancyGrid& planning, double step, PlanResult& res,
                          ReplanRecord& rec) const;
  Trajectory pad(const Trajectory& t, double duration) const;
  /// The retreat from `start` (at rest at t_c) back along the flown path before time `from`
  /// on it: empty when none is free; `target_time` = when the flown path passed its end.
  Trajectory retreat(const State& start, double from, const OccupancyGrid& safe, double step, double& target_time) const;

  Planner& planner_;
  MissionConfig cfg_;
  int dim_, order_;
  VecX goal_;
  Limits brake_;
  double vmax_ref_;
  Trajectory past_, tail_, intent_;
  double intent_vmax_ = kInf, intent_amax_ = kInf;  ///< limits the intent was planned under
  double now_ = 0, t_c_ = 0;
  GlobalPlanner global_planner_;
  GlobalPath global_;
  double last_global_ = -kInf;
  std::uint64_t cycles_ = 0;
  int stalled_ = 0;  ///< consecutive replans at rest without a committed plan
  int detours_ = 0;  ///< consecutive committed plans that detoured
  double retreat_from_ = -1;  ///< a retreat continues from this time of the flown path (-1: from t_c)
  double progress_ref_time_ = 0, progress_ref_length_ = kInf;
};

}  // namespace canopy
