#include "canopy/search/input_sampling.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

namespace canopy {

namespace {
constexpr std::uint32_t kNone = KeyIndex::kNone;
const SearchKey kGoalKey{~0ULL, ~0ULL, ~0ULL};

}  // namespace

const char* to_string(ControlKind c) { return c == ControlKind::acc ? "acc" : "jerk"; }

ControlKind parse_control_kind(const std::string& s) {
  if (s == "acc") return ControlKind::acc;
  if (s == "jerk") return ControlKind::jerk;
  throw InvalidArgument(fmt::format("control must be 'acc' or 'jerk', got '{}'", s));
}

Dynamics InputSamplingOptions::dynamics() const {
  Dynamics d;
  d.dim = dim;
  d.order = control == ControlKind::acc ? 2 : 3;
  d.limits = limits;
  return d;
}

void InputSamplingOptions::validate() const {
  dynamics().validate();
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw InvalidArgument(fmt::format("input sampling: {} must be positive, got {}", name, v));
  };
  positive(rho, "rho");
  positive(u_max, "u_max");
  positive(dt, "dt");
  positive(position_resolution, "position_resolution");
  positive(velocity_resolution, "velocity_resolution");
  positive(acceleration_resolution, "acceleration_resolution");
  positive(max_duration, "max_duration");
  if (levels < 1 || levels > 10) throw InvalidArgument(fmt::format("input sampling: levels must be in 1..10, got {}", levels));
  if (!(epsilon >= 1) || !std::isfinite(epsilon)) throw InvalidArgument("input sampling: epsilon must be >= 1");
  const double bound = control == ControlKind::acc ? limits.amax : limits.jmax;
  if (u_max > bound)
    throw InvalidArgument(fmt::format("input sampling: u_max {} exceeds the {} limit {}", u_max,
                                      control == ControlKind::acc ? "acceleration" : "jerk", bound));
  collision.validate();
}

InputSamplingPlanner::InputSamplingPlanner(InputSamplingOptions options)
    : opt_(options), dyn_((opt_.validate(), opt_.dynamics())), solver_(dyn_, BvpOptions{opt_.rho, opt_.max_duration}) {
  const int d = opt_.dim;
  const int per = 2 * opt_.levels + 1;
  int total = 1;
  for (int i = 0; i < d; ++i) total *= per;
  for (int idx = 0; idx < total; ++idx) {
    VecX u(d);
    int r = idx;
    double u2 = 0;  // |u|^2 (explicit loop: Eigen's vectorised norm trips g++ 12's -Warray-bounds)
    for (int i = 0; i < d; ++i) {
      const int k = r % per - opt_.levels;
      r /= per;
      u[i] = opt_.u_max * k / opt_.levels;
      u2 += u[i] * u[i];
    }
    inputs_.push_back(u);
    input_cost_.push_back((opt_.rho + u2) * opt_.dt);
  }
}

SearchKey InputSamplingPlanner::key_of(const State& s) const {
  auto q = [](double x, double res) {
    const double r = std::round(x / res);
    const auto v = static_cast<std::int64_t>(std::clamp(r, -1048575.0, 1048575.0)) + 1048576;
    return static_cast<std::uint64_t>(v);  // 21 bits
  };
  SearchKey k;
  for (int i = 0; i < s.dim(); ++i) {
    k.a |= q(s(0, i), opt_.position_resolution) << (21 * i);
    k.b |= q(s(1, i), opt_.velocity_resolution) << (21 * i);
    if (s.order() == 3) k.c |= q(s(2, i), opt_.acceleration_resolution) << (21 * i);
  }
  return k;
}

bool InputSamplingPlanner::primitive(const State& s, const VecX& u, PolySegment& seg, double& speed) const {
  const int d = s.dim();
  const double T = opt_.dt;
  const double tol = 1e-9;
  const Limits& L = dyn_.limits;
  const bool jerk = dyn_.order == 3;
  seg = PolySegment(d, jerk ? 4 : 3, T);
  double sum = 0;
  for (int i = 0; i < d; ++i) {
    const double p = s(0, i), v = s(1, i), a = jerk ? s(2, i) : u[i];
    double vmax_abs;
    if (jerk) {
      const double j = u[i];
      seg.coeff(i, 0) = p;
      seg.coeff(i, 1) = v;
      seg.coeff(i, 2) = a / 2;
      seg.coeff(i, 3) = j / 6;
      const double aT = a + j * T;
      if (std::abs(aT) > L.amax + tol || std::abs(a) > L.amax + tol) return false;
      const double vT = v + a * T + j * T * T / 2;
      vmax_abs = std::max(std::abs(v), std::abs(vT));
      if (j != 0) {
        const double ts = -a / j;
        if (ts > 0 && ts < T) vmax_abs = std::max(vmax_abs, std::abs(v + a * ts + j * ts * ts / 2));
      }
    } else {
      seg.coeff(i, 0) = p;
      seg.coeff(i, 1) = v;
      seg.coeff(i, 2) = a / 2;
      vmax_abs = std::max(std::abs(v), std::abs(v + a * T));
    }
    if (vmax_abs > L.vmax + tol) return false;
    sum += vmax_abs * vmax_abs;
  }
  speed = std::sqrt(sum) * (1 + 1e-9) + 1e-12;
  return true;
}

PlanResult InputSamplingPlanner::plan(const PlanRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult res;
  res.epsilon = opt_.epsilon;
  PlanStats& st = res.stats;
  auto finish = [&](PlanStatus s, std::string msg) { return finish_result(res, s, std::move(msg), t0); };
  visited_.clear();
  index_.clear();
  open_.clear();
  nodes_.clear();
  std::vector<PolySegment> finals;

  if (auto bad = check_request(req, dyn_, st.collision_checks)) return finish(bad->first, bad->second);
  const OccupancyGrid& map = *req.map;
  const CollisionChecker checker(opt_.collision, req.clearance);
  const GoalRegion& goal = req.goal;
  const double eps = opt_.epsilon;
  auto h_of = [&](const State& s) { return heuristic_cost(opt_.heuristic, s, goal, dyn_.limits, opt_.rho); };
  auto over_checks = [&] {
    return work_units(st, req.budget.work_cost) > static_cast<double>(req.budget.collision_checks);
  };
  const VecX zero = VecX::Zero(opt_.dim);

  {
    bool ins = false;
    index_.insert(key_of(req.start), 0, ins);
    Node n;
    n.state = req.start;
    n.g = 0;
    n.h = h_of(req.start);
    nodes_.push_back(n);
    open_.push({eps * n.h, 0.0, 0, kNone, kNone});
  }
  std::uint32_t goal_node = kNone;
  PolySegment seg;
  double speed = 0;
  while (!open_.empty()) {
    if (req.cancel && req.cancel->load(std::memory_order_relaxed)) return finish(PlanStatus::cancelled, "cancelled");
    if (st.expansions >= req.budget.expansions) return finish(PlanStatus::budget_exhausted, "expansion budget exhausted");
    if (std::isfinite(req.budget.wall_ms) && elapsed_ms(t0) > req.budget.wall_ms)
      return finish(PlanStatus::budget_exhausted, "wall-clock budget exhausted");
    st.peak_workspace = std::max(st.peak_workspace, nodes_.size() + open_.size());
    const OpenEntry e = open_.pop();
    if (nodes_[e.node].closed || e.g > nodes_[e.node].g) continue;
    const std::uint32_t ni = e.node;
    nodes_[ni].closed = true;
    if (ni == goal_node) break;
    ++st.expansions;
    const State s = nodes_[ni].state;
    const double gs = nodes_[ni].g;
    if (opt_.record_visited) visited_.push_back(s.pos());
    if (in_goal_region(s, goal)) {
      if (!goal.exact_final) {
        goal_node = ni;
        break;
      }
      PolySegment fs;
      ++st.online_bvps;
      const BvpResult br = solver_.solve(s, *goal.exact_final, fs);
      if (br.ok()) {
        const bool free = checker.segment_free(map, fs, zero, speed_bound(fs) * (1 + 1e-6) + 1e-9, st.collision_checks);
        if (over_checks()) return finish(PlanStatus::budget_exhausted, "work budget exhausted");
        if (free) {
          bool ins = false;
          const auto gi = index_.insert(kGoalKey, static_cast<std::uint32_t>(nodes_.size()), ins);
          if (ins) {
            Node gn;
            gn.state = *goal.exact_final;
            nodes_.push_back(gn);
          }
          goal_node = gi;
          const double g2 = gs + br.cost;
          if (g2 < nodes_[gi].g) {
            nodes_[gi].g = g2;
            nodes_[gi].parent = ni;
            finals.push_back(fs);
            nodes_[gi].input = static_cast<std::uint32_t>(finals.size() - 1) | 0x80000000u;
            open_.push({g2, g2, gi, ni, 0});
          }
        }
      }
    }
    for (std::uint32_t k = 0; k < inputs_.size(); ++k) {
      if (!primitive(s, inputs_[k], seg, speed)) continue;
      State to = seg.state_at(opt_.dt, dyn_.order);
      const SearchKey key = key_of(to);
      bool inserted = false;
      const auto idx = index_.insert(key, static_cast<std::uint32_t>(nodes_.size()), inserted);
      if (inserted) {
        Node m;
        m.state = to;
        m.h = h_of(to);
        nodes_.push_back(m);
      }
      if (nodes_[idx].closed) continue;
      ++st.generated;
      const double g2 = gs + input_cost_[k];
      if (g2 >= nodes_[idx].g) continue;
      const bool free = checker.segment_free(map, seg, zero, speed, st.collision_checks);
      if (over_checks()) return finish(PlanStatus::budget_exhausted, "work budget exhausted");
      if (!free) continue;
      Node& m = nodes_[idx];
      // A de-duplicated state keeps the exact state of the primitive that reached it best, so
      // the plan stays continuous (successors are generated from the stored state).
      m.state = to;
      m.h = h_of(to);
      m.g = g2;
      m.parent = ni;
      m.input = k;
      open_.push({g2 + eps * m.h, g2, idx, ni, k});
    }
  }
  if (goal_node == kNone || !nodes_[goal_node].closed)
    return finish(PlanStatus::no_path, "the open list is exhausted: no sequence of inputs reaches the goal");

  std::vector<std::uint32_t> chain;
  for (std::uint32_t i = goal_node; nodes_[i].parent != kNone; i = nodes_[i].parent) chain.push_back(i);
  Trajectory traj;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const Node& n = nodes_[*it];
    if (n.input & 0x80000000u) {
      traj.append(finals[n.input & 0x7fffffffu]);
    } else {
      PolySegment p;
      double sp = 0;
      primitive(nodes_[n.parent].state, inputs_[n.input], p, sp);
      traj.append(p);
    }
  }
  if (traj.empty()) {
    // Start already in the goal region: a zero-length plan in the start state (all of its
    // derivatives, so a moving start is not reported at rest).
    PolySegment hold(opt_.dim, dyn_.order, 0.0);
    for (int i = 0; i < opt_.dim; ++i)
      for (int k = 0; k < dyn_.order; ++k) hold.coeff(i, k) = req.start(k, i) / (k == 2 ? 2.0 : 1.0);
    traj.append(hold);
  }
  res.trajectory = std::move(traj);
  res.cost = nodes_[goal_node].g;
  return finish(PlanStatus::solved, "solved");
}

}  // namespace canopy
