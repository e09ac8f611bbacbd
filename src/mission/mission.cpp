#include "canopy/mission/mission.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <fmt/format.h>

#include "canopy/bvp/bvp.hpp"
#include "canopy/core/error.hpp"
#include "canopy/mission/braking.hpp"
#include "canopy/search/heuristic.hpp"
#include "canopy/mission/local_window.hpp"

namespace canopy {

const char* to_string(TimingMode m) { return m == TimingMode::work ? "work" : "wall"; }

TimingMode parse_timing_mode(const std::string& s) {
  if (s == "work") return TimingMode::work;
  if (s == "wall") return TimingMode::wall;
  throw InvalidArgument(fmt::format("timing '{}': expected work or wall", s));
}

const char* to_string(ReplanEvent e) {
  switch (e) {
    case ReplanEvent::committed: return "plan";
    case ReplanEvent::no_plan: return "no plan";
    case ReplanEvent::over_budget: return "over budget";
    case ReplanEvent::late_plan: return "late plan";
    case ReplanEvent::unsafe_commit: return "unsafe commit";
    case ReplanEvent::bad_start: return "bad start";
    case ReplanEvent::brake_to_limits: return "brake to limits";
  }
  return "?";
}

bool is_timeout(ReplanEvent e, PlanStatus status) {
  return e == ReplanEvent::over_budget || e == ReplanEvent::late_plan ||
         (e == ReplanEvent::no_plan && status == PlanStatus::budget_exhausted);
}

const char* to_string(LocalObjective o) { return o == LocalObjective::ball ? "ball" : "target"; }

LocalObjective parse_local_objective(const std::string& s) {
  if (s == "ball") return LocalObjective::ball;
  if (s == "target") return LocalObjective::target;
  throw InvalidArgument(fmt::format("local objective '{}': expected ball or target", s));
}

void MissionConfig::validate(int dim) const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw InvalidArgument(fmt::format("mission: {} must be positive", name));
  };
  positive(replan_period, "replan_period");
  positive(budget_ms, "budget_ms");
  try {
    work.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(fmt::format("mission: {}", e.what()));
  }
  positive(local_goal_tolerance, "local_goal_tolerance");
  positive(goal_tolerance, "goal_tolerance");
  if (!(cruise_fraction > 0 && cruise_fraction <= 1)) throw InvalidArgument("mission: cruise_fraction must be in (0, 1]");
  if (!(shot_radius >= 0) || !std::isfinite(shot_radius)) throw InvalidArgument("mission: shot_radius must be >= 0");
  for (double o : target_offsets)
    if (!(o > 0) || !std::isfinite(o)) throw InvalidArgument("mission: target_offsets must be positive");
  if (!(plan_hysteresis >= 0 && plan_hysteresis < 1))
    throw InvalidArgument("mission: plan_hysteresis must be in [0, 1)");
  if (!(unfinished_penalty >= 0) || !std::isfinite(unfinished_penalty))
    throw InvalidArgument("mission: unfinished_penalty must be >= 0");
  if (!(stop_speed > 0) || !std::isfinite(stop_speed)) throw InvalidArgument("mission: stop_speed must be positive");
  if (!(progress_window > 0) || !std::isfinite(progress_window) || !(progress_min >= 0) || !std::isfinite(progress_min))
    throw InvalidArgument("mission: progress_window must be positive and progress_min >= 0");
  if (!(robot_radius >= 0) || !std::isfinite(robot_radius)) throw InvalidArgument("mission: robot_radius must be >= 0");
  if (!(local_goal_margin >= 0)) throw InvalidArgument("mission: local_goal_margin must be >= 0");
  if (!(retreat_distance >= 0) || !std::isfinite(retreat_distance))
    throw InvalidArgument("mission: retreat_distance must be finite and >= 0");
  if (retreat_after < 1) throw InvalidArgument("mission: retreat_after must be >= 1");
  if (!(detour_ratio == 0 || detour_ratio >= 1) || !std::isfinite(detour_ratio))
    throw InvalidArgument("mission: detour_ratio must be 0 or >= 1");
  if (detour_streak < 1) throw InvalidArgument("mission: detour_streak must be >= 1");
  if (budget_ms > replan_period * 1000 + 1e-9)
    throw InvalidArgument("mission: budget_ms must not exceed the replan period (the planning latency)");
  if (window_size.size() != 0) {
    if (window_size.size() != dim) throw InvalidArgument("mission: window_size needs one entry per axis");
    for (int a = 0; a < dim; ++a) positive(window_size[a], "window_size");
  }
  global.validate();
  collision.validate();
}

ReplanLoop::ReplanLoop(Planner& planner, MissionConfig config, const VecX& start, const VecX& goal)
    : planner_(planner), cfg_(std::move(config)), global_planner_(cfg_.global) {
  const Dynamics& dyn = planner_.dynamics();
  dim_ = dyn.dim;
  order_ = dyn.order;
  cfg_.validate(dim_);
  if (start.size() != dim_ || goal.size() != dim_) throw InvalidArgument("mission: start/goal of the wrong dimension");
  if (cfg_.window_size.size() == 0) cfg_.window_size = VecX::Constant(dim_, 20.0);
  goal_ = goal;
  brake_ = dyn.limits;
  vmax_ref_ = dyn.limits.vmax;
  past_.append(hold_segment(start, cfg_.replan_period, 4));
  t_c_ = cfg_.replan_period;
  now_ = 0;
}

Trajectory ReplanLoop::retreat(const State& start, double from, const OccupancyGrid& safe, double step,
                               double& target_time) const {
  // Points of the flown path behind the robot, every 0.25 m of arc up to retreat_distance
  // (sampled every 0.05 s back from t_c).
  const VecX p0 = start.pos();
  std::vector<VecX> back;
  std::vector<double> when;
  double arc = 0;
  VecX prev = p0;
  for (double t = from; t > 0 && arc < cfg_.retreat_distance;) {
    t = std::max(0.0, t - 0.05);
    const VecX p = past_.eval(0, t);
    arc += (p - prev).norm();
    prev = p;
    if (arc >= 0.25 * static_cast<double>(back.size() + 1)) {
      back.push_back(p);
      when.push_back(t);
    }
  }
  // The farthest such point the planner's rest-to-rest BVP reaches (a straight line: every axis
  // is the same polynomial scaled, within the current limits) free on the safety map.
  const BvpSolver solver(planner_.dynamics(), BvpOptions{planner_.rho()});
  for (std::size_t k = back.size(); k-- > 0;) {
    PolySegment seg;
    if (!solver.solve(start, State::at_rest(back[k], order_), seg).ok()) continue;
    Trajectory traj;
    traj.append(seg);
    if (trajectory_free(safe, traj, step)) {
      target_time = when[k];
      return traj;
    }
  }
  return {};
}

double ReplanLoop::budget_scale() const {
  const double v = planner_.dynamics().limits.vmax;
  if (!std::isfinite(vmax_ref_) || !std::isfinite(v) || !(v > 0)) return 1.0;
  return std::max(1.0, vmax_ref_ / v);
}

Trajectory ReplanLoop::pad(const Trajectory& t, double duration) const {
  // t sliced to `duration`, held at its end (or at the committed end) when shorter.
  Trajectory out = t.slice(0, duration);
  const double have = out.duration();
  if (have < duration - 1e-12) {
    const VecX end = out.empty() ? VecX(past_.eval(0, past_.duration())) : VecX(out.eval(0, have));
    out.append(hold_segment(end, duration - have, 4));
  }
  return out;
}

void ReplanLoop::commit(const Trajectory& piece, const Trajectory& tail) {
  for (const auto& s : piece.segments())
    if (s.duration() > 0) past_.append(s);
  tail_ = tail;
}

namespace {

/// Arc length along `path` from its start to its point nearest `p`, plus the distance from
/// there to p; the straight distance from the start when the path has fewer than 2 points.
double way_to(const std::vector<VecX>& path, const VecX& from, const VecX& p) {
  if (path.size() < 2) return (p - from).norm();
  double best = kInf, way = kInf, arc = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const VecX ab = path[i] - path[i - 1];
    const double len = ab.norm();
    const double t = len > 0 ? std::clamp((p - path[i - 1]).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    const double d = (path[i - 1] + t * ab - p).norm();
    if (d < best) {
      best = d;
      way = arc + t * len + d;
    }
    arc += len;
  }
  return std::max(way, (p - from).norm());
}

/// The fastest speed along unit direction `u` under per-axis bound `bound`.
double box_speed(const VecX& u, double bound) {
  double m = 0;
  for (int i = 0; i < u.size(); ++i) m = std::max(m, std::abs(u[i]));
  return m > 0 ? bound / m : 0.0;
}

/// The largest speed <= v_max along `u` at `p` (zero acceleration) whose braking trajectory
/// is free on `safe` (bisection; 0 when even a slow pass is not).
double pass_speed(const OccupancyGrid& safe, const VecX& p, const VecX& u, double v_max, const Limits& brake,
                  int order, double step) {
  auto ok = [&](double v) {
    State s = State::at_rest(p, order);
    for (int i = 0; i < p.size(); ++i) s(1, i) = v * u[i];
    return trajectory_free(safe, braking_trajectory(s, brake), step);
  };
  if (ok(v_max)) return v_max;
  double lo = 0, hi = v_max;
  for (int it = 0; it < 10; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

/// The target moved sideways (across unit direction `u`) by +-each offset within `tolerance`,
/// nearest first; in 3D along two axes across u.
std::vector<State> target_alternatives(const State& target, const VecX& u, const std::vector<double>& offsets,
                                       double tolerance) {
  std::vector<State> out;
  const int dim = static_cast<int>(u.size());
  if (offsets.empty() || !(u.norm() > 0)) return out;
  std::vector<VecX> side;
  if (dim == 2) {
    VecX n(2);
    n << -u[1], u[0];
    side.push_back(n);
  } else {
    VecX n1(3);
    n1 << -u[1], u[0], 0;  // horizontal, across u
    if (n1.norm() < 0.1) n1 << 1, 0, 0;
    n1.normalize();
    VecX n2(3);  // u x n1
    n2 << u[1] * n1[2] - u[2] * n1[1], u[2] * n1[0] - u[0] * n1[2], u[0] * n1[1] - u[1] * n1[0];
    side.push_back(n1);
    side.push_back(n2.normalized());
  }
  std::vector<double> sorted = offsets;
  std::sort(sorted.begin(), sorted.end());
  for (double o : sorted) {
    if (o > tolerance) break;
    for (const VecX& n : side)
      for (double sgn : {1.0, -1.0}) {
        State s = target;
        for (int i = 0; i < dim; ++i) s(0, i) += sgn * o * n[i];
        out.push_back(s);
      }
  }
  return out;
}

}  // namespace

void ReplanLoop::keep_previous_plan(const PlanRequest& req, const OccupancyGrid& planning, double step,
                                    PlanResult& res, ReplanRecord& rec) const {
  const Dynamics& dyn = planner_.dynamics();
  if (intent_.empty() || intent_vmax_ != dyn.limits.vmax || intent_amax_ != dyn.limits.amax) return;
  if (intent_.state_at(0, order_).max_abs_diff(req.start) > 1e-6) return;
  // The kept plan: the intent, plus a final segment to the target when the target moved.
  Trajectory kept = intent_;
  const State end = kept.state_at(kept.duration(), order_);
  std::uint64_t checks = 0, bvps = 0;
  if (req.goal.exact_final) {
    const State& fin = *req.goal.exact_final;
    if (end.max_abs_diff(fin) > 1e-6) {
      const BvpSolver solver(dyn, BvpOptions{planner_.rho()});
      PolySegment seg;
      ++bvps;
      if (!solver.solve(end, fin, seg).ok()) return;
      kept.append(seg);
    }
  } else if ((end.pos() - req.goal.position).norm() > req.goal.tolerance) {
    return;
  }
  const bool free = trajectory_free(planning, kept, step, &checks);
  // The check is planning work: charged to this replan like the planner's own.
  res.stats.collision_checks += checks;
  res.stats.online_bvps += bvps;
  if (!free) return;
  const double cost = planner_.rho() * kept.duration() + kept.effort(order_);
  if (!(res.cost < (1 - cfg_.plan_hysteresis) * cost)) {
    res.trajectory = std::move(kept);
    res.cost = cost;
    rec.kept_plan = true;
  }
}

ReplanRecord ReplanLoop::replan(const OccupancyGrid& known) {
  if (known.dim() != dim_) throw InvalidArgument("mission: known map of the wrong dimension");
  ReplanRecord rec;
  rec.index = cycles_++;
  rec.time = now_;
  rec.plan_start = t_c_;
  rec.state = state_at(now_);
  const State start = state_at(t_c_);
  rec.start = start;
  const double scale = budget_scale();
  rec.budget_ms = cfg_.budget_ms * scale;
  const VecX start_pos = start.pos();

  // Global path: at its own rate, or when the known map blocks it.
  // It plans on the known map grown by the robot radius (unknown counted as free), so it
  // does not route through gaps the robot cannot pass.
  OccupancyGrid known_free = known;
  known_free.policy().unknown_is_occupied = false;
  known_free.policy().outside_is_occupied = true;
  // With a clearance, passages narrower than radius + clearance are avoided whenever another
  // route exists (the local planner's graphs rarely thread a gap a few cm wider than the robot):
  // the global planner tries the map grown by both first, and a kept path that passes such a
  // gap is replaced by a wide one even when that is longer.
  const bool wide_first = cfg_.global.clearance > 0;
  const OccupancyGrid grown = planning_map(known_free, cfg_.robot_radius, cfg_.collision);
  // Only the part ahead of the robot counts: cells it has flown past may close behind it (a
  // trunk seen more fully after passing it) without blocking anything.
  GlobalPath ahead;
  if (global_.found) {
    ahead.found = true;
    ahead.waypoints = remaining_path(global_.waypoints, start_pos);  // from the robot (its own cell is not checked)
  }
  const bool blocked = global_.found && global_planner_.blocked(grown, ahead);
  if (!global_.found || blocked || now_ - last_global_ >= cfg_.global.replan_period - 1e-9) {
    const OccupancyGrid wide =
        wide_first ? planning_map(known_free, cfg_.robot_radius + cfg_.global.clearance, cfg_.collision) : OccupancyGrid();
    GlobalPath fresh;
    bool fresh_wide = false;
    if (wide_first) {
      fresh = global_planner_.plan(wide, start_pos, goal_);
      fresh_wide = fresh.found;
    }
    if (!fresh.found) fresh = global_planner_.plan(grown, start_pos, goal_);
    const bool narrow = wide_first && global_.found && !blocked && fresh_wide && global_planner_.blocked(wide, ahead);
    // Hysteresis: a free path is kept unless the new one is clearly shorter than what is left of it.
    const bool keep = global_.found && !blocked && !narrow && fresh.found &&
                      remaining_length(global_.waypoints, start_pos) <= fresh.length + cfg_.global.switch_margin;
    if (!keep) {
      global_ = std::move(fresh);
      rec.global_replanned = true;
    }
    last_global_ = now_;
  }
  rec.global_length = global_.found ? remaining_length(global_.waypoints, start_pos) : kInf;
  // Progress along the global path (FlightEvent::no_progress).
  if (std::isfinite(rec.global_length)) {
    if (!std::isfinite(progress_ref_length_) || rec.global_length < progress_ref_length_ - cfg_.progress_min) {
      if (std::isfinite(progress_ref_length_)) planner_.on_flight_event(FlightEvent::progress);
      progress_ref_length_ = rec.global_length;
      progress_ref_time_ = now_;
    } else if (now_ - progress_ref_time_ >= cfg_.progress_window * scale - 1e-9) {
      planner_.on_flight_event(FlightEvent::no_progress);
      rec.no_progress = true;
      progress_ref_length_ = rec.global_length;
      progress_ref_time_ = now_;
    }
  }

  // Local window: planning map (unknown free) and safety map (unknown occupied).
  OccupancyGrid window = extract_window(known, start_pos, cfg_.window_size);
  window.policy().unknown_is_occupied = false;
  window.policy().outside_is_occupied = true;
  const OccupancyGrid planning = planning_map(window, cfg_.robot_radius, cfg_.collision);
  // Its clearance field: edges are checked by sphere tracing. Like the inflation, the field
  // is a product of the mapping side and is not counted as planning work.
  const ClearanceField planning_field(planning);
  // Cells no accepted plan can enter: the obstacle-aware heuristic's map (planning work: the
  // planner charges its distance field; this inflation is map-side like the planning map).
  const OccupancyGrid forbidden = forbidden_map(window, cfg_.robot_radius);
  // The window's known obstacles alone (unknown and outside free), grown like the planning map:
  // what the target's braking must clear. Built on first use.
  std::optional<OccupancyGrid> obstacles;
  auto obstacles_only = [&]() -> const OccupancyGrid& {
    if (!obstacles) {
      OccupancyGrid w = window;
      w.policy().unknown_is_occupied = false;
      w.policy().outside_is_occupied = false;
      obstacles = planning_map(w, cfg_.robot_radius, cfg_.collision);
    }
    return *obstacles;
  };
  window.policy().unknown_is_occupied = true;
  OccupancyGrid safe = planning_map(window, cfg_.robot_radius, cfg_.collision);
  const double step = collision_step(known.resolution(), cfg_.collision);

  // The rest of the global path from the robot (a kept path's passed waypoints dropped).
  const std::vector<VecX> path = global_.found ? remaining_path(global_.waypoints, start_pos) : std::vector<VecX>{};
  const LocalGoal lg = local_goal(path, goal_, planning, cfg_.local_goal_margin, &known);
  rec.local_goal = lg.found ? lg.position : goal_;
  rec.local_goal_is_mission_goal = lg.mission_goal && !lg.moved;

  const Dynamics& dyn = planner_.dynamics();
  rec.vmax = dyn.limits.vmax;
  rec.amax = dyn.limits.amax;
  Trajectory plan;
  bool accepted = false;
  if (!dyn.admits(start, 1e-6)) {
    rec.event = ReplanEvent::brake_to_limits;
    rec.status = PlanStatus::invalid_start;
  } else {
    PlanRequest req;
    req.map = &planning;
    req.clearance = &planning_field;
    if (cfg_.obstacle_heuristic) req.forbidden = &forbidden;
    req.start = start;
    req.goal.position = rec.local_goal;
    req.goal.tolerance = cfg_.local_goal_tolerance;
    // The mission goal is a ball (success = within goal_tolerance): plan into that ball.
    if (rec.local_goal_is_mission_goal) req.goal.tolerance = cfg_.goal_tolerance;
    if (cfg_.objective == LocalObjective::target) {
      // The target: at a local goal, cruise along the global path; at the mission goal, rest
      // (stop_at_goal) or pass through at a speed the known-free space beyond can brake from.
      VecX u = lg.tangent.size() == dim_ ? lg.tangent : VecX::Zero(dim_);
      if (rec.local_goal_is_mission_goal || !(u.norm() > 0)) {
        const VecX d = rec.local_goal - start_pos;
        u = d.norm() > 1e-9 ? VecX(d / d.norm()) : VecX::Zero(dim_);
      }
      // The cruise speed there is capped so that the target can still brake to rest along the
      // path within the window's known obstacles (unknown counted free): no target aims at a
      // trunk at full speed.
      double speed = cfg_.cruise_fraction * box_speed(u, dyn.limits.vmax);
      if (rec.local_goal_is_mission_goal)
        speed = cfg_.stop_at_goal ? 0.0 : pass_speed(safe, rec.local_goal, u, speed, brake_, order_, step);
      else if (cfg_.braking_target)
        speed = pass_speed(obstacles_only(), rec.local_goal, u, speed, dyn.limits, order_, step);
      State target = State::at_rest(rec.local_goal, order_);
      for (int i = 0; i < dim_; ++i) target(1, i) = speed * u[i];
      rec.target_velocity = target.vel();
      req.goal.exact_final = target;
      req.goal.final_alternatives = target_alternatives(target, u, cfg_.target_offsets, req.goal.tolerance);
      req.goal.shot_radius = cfg_.shot_radius;
      req.goal.unfinished_cost = cfg_.unfinished_penalty * planner_.rho();
    }
    if (cfg_.timing == TimingMode::work) {
      req.budget = Budget::work_ms(rec.budget_ms, cfg_.work);
    } else {
      req.budget.wall_ms = rec.budget_ms;
    }
    PlanResult res = planner_.plan(req);
    if (cfg_.plan_hysteresis > 0 && res.solved()) keep_previous_plan(req, planning, step, res, rec);
    rec.planned = true;
    rec.status = res.status;
    rec.collision_checks = res.stats.collision_checks;
    rec.expansions = res.stats.expansions;
    rec.wall_ms = res.stats.time_ms;
    rec.online_bvps = res.stats.online_bvps;
    rec.plan_graph_edges = res.stats.plan_graph_edges;
    rec.full_graph = res.stats.full_graph;
    rec.generated = res.stats.generated;
    rec.bound_tests = res.stats.bound_tests;
    rec.field_cells = res.stats.field_cells;
    rec.planning_ms = cfg_.timing == TimingMode::work ? work_ms(res.stats, cfg_.work) : res.stats.time_ms;
    if (!res.solved()) {
      rec.event = ReplanEvent::no_plan;
      rec.message = res.message.empty() ? "not solved" : res.message;
    } else if (rec.planning_ms > cfg_.replan_period * scale * 1000) {
      rec.event = ReplanEvent::late_plan;  // found after the plan should have started
    } else if (rec.planning_ms > rec.budget_ms) {
      rec.event = ReplanEvent::over_budget;  // found, but after its budget: a timeout
    } else if (res.trajectory.empty() || res.trajectory.state_at(0, order_).max_abs_diff(start) > 1e-6) {
      rec.event = ReplanEvent::bad_start;
    } else {
      plan = std::move(res.trajectory);
      accepted = true;
    }
  }

  // The next commit covers one (scaled) period; after a speed switch the scale is the new one.
  const double period = cfg_.replan_period * budget_scale();
  rec.period = period;
  if (accepted) {
    Trajectory extended = plan;
    if (extended.duration() < period) {
      const State end = extended.state_at(extended.duration(), order_);
      const Trajectory stop = braking_trajectory(end, brake_);
      for (const auto& s : stop.segments()) extended.append(s);
    }
    const Trajectory piece = pad(extended, period);
    const State piece_end = piece.state_at(piece.duration(), order_);
    const Trajectory tail = braking_trajectory(piece_end, brake_);
    if (trajectory_free(safe, piece, step) && trajectory_free(safe, tail, step)) {
      commit(piece, tail);
      intent_ = plan.slice(period, plan.duration());
      intent_vmax_ = dyn.limits.vmax;
      intent_amax_ = dyn.limits.amax;
      rec.committed = true;
      rec.event = ReplanEvent::committed;
      stalled_ = 0;
      retreat_from_ = -1;
      rec.detour = cfg_.detour_ratio > 0 &&
                   plan.path_length(0.05) > cfg_.detour_ratio * way_to(path, start_pos, rec.local_goal) + 2.0;
      detours_ = rec.detour ? detours_ + 1 : 0;
      if (detours_ >= cfg_.detour_streak) {
        rec.detour_event = true;
        detours_ = 0;
        planner_.on_flight_event(FlightEvent::detour);
      }
    } else {
      rec.event = ReplanEvent::unsafe_commit;
    }
  }
  if (!rec.committed) {
    // A standstill repeats the same query: after retreat_after of them, back up.
    const bool at_rest = start.max_abs_diff(State::at_rest(start.pos(), order_)) <= 1e-9;
    stalled_ = at_rest ? stalled_ + 1 : 0;
    if (cfg_.retreat_distance > 0 && stalled_ >= cfg_.retreat_after && tail_.duration() <= 1e-12) {
      // A second retreat in a row continues back along the path flown before the first one
      // (the path since then is the first retreat itself).
      double target_time = 0;
      Trajectory back = retreat(start, retreat_from_ >= 0 ? retreat_from_ : t_c_, safe, step, target_time);
      if (!back.empty()) {
        tail_ = std::move(back);
        rec.retreat = true;
        stalled_ = 0;
        retreat_from_ = target_time;
      }
    }
    // Follow the braking trajectory verified at the previous commit (or the retreat).
    const Trajectory piece = pad(tail_, period);
    const Trajectory rest = tail_.slice(period, tail_.duration());
    commit(piece, rest);
    intent_.clear();
  }
  now_ = t_c_;
  t_c_ = past_.duration();
  return rec;
}

}  // namespace canopy
