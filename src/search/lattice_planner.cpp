#include "canopy/search/lattice_planner.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

namespace canopy {

namespace {
constexpr std::uint32_t kNone = KeyIndex::kNone;
constexpr std::uint32_t kStartBit = 0x80000000u;  // edge id of an online start BVP
constexpr std::uint32_t kFinalBit = 0x40000000u;  // edge id of an exact final BVP segment
constexpr std::uint32_t kIdMask = 0x3fffffffu;
const SearchKey kGoalKey{~0ULL, ~0ULL, ~0ULL};
const SearchKey kStartKey{~0ULL, ~0ULL, ~1ULL};

}  // namespace

void LatticePlannerOptions::validate() const {
  if (!(epsilon >= 1) || !std::isfinite(epsilon))
    throw InvalidArgument(fmt::format("epsilon must be finite and >= 1, got {}", epsilon));
  if (!(start_cost_factor > 0)) throw InvalidArgument("start_cost_factor must be positive");
  collision.validate();
}

LatticePlanner::LatticePlanner(LatticeGraphPtr graph, LatticePlannerOptions options)
    : graph_(std::move(graph)),
      opt_(options),
      solver_(graph_ ? graph_->dynamics() : Dynamics{}, graph_ ? graph_->params().bvp_options() : BvpOptions{}) {
  if (!graph_) throw InvalidArgument("LatticePlanner: null graph");
  if (graph_->num_vertices() == 0) throw InvalidArgument("LatticePlanner: the graph has no vertex");
  opt_.validate();
  start_bound_.emplace(graph_->params());
  edge_speed_.resize(graph_->num_edges());
  tbb::parallel_for(std::size_t{0}, graph_->num_edges(), [&](std::size_t e) {
    // round up so the float never under-estimates the bound
    edge_speed_[e] = static_cast<float>(speed_bound(graph_->segment(e)) * (1 + 1e-6) + 1e-9);
  });
}

SearchKey LatticePlanner::key_of(std::uint32_t vertex, const std::array<int, 3>& t) const {
  return SearchKey{vertex,
                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(t[0])) |
                       (static_cast<std::uint64_t>(static_cast<std::uint32_t>(t[1])) << 32),
                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(t[2]))};
}

State LatticePlanner::node_state(const Node& n) const {
  VecX off = graph_->tile_origin(n.tile);
  off += anchor_;
  return graph_->vertex(n.vertex).translated(off);
}

std::size_t LatticePlanner::connect_start(const State& start_rel, PlanStats& stats) {
  const LatticeGraph& g = *graph_;
  const int d = g.dim();
  const int r = g.params().tiled ? 1 : 0;
  double bound = opt_.start_cost_factor * g.dispersion();
  if (!std::isfinite(bound)) bound = kInf;
  for (int attempt = 0; attempt < 2; ++attempt, bound *= 4) {
    start_candidates_.clear();
    for (int tz = (d == 3 ? -r : 0); tz <= (d == 3 ? r : 0); ++tz)
      for (int ty = -r; ty <= r; ++ty)
        for (int tx = -r; tx <= r; ++tx) {
          const std::array<int, 3> tile{tx, ty, tz};
          const VecX off = g.tile_origin(tile);
          for (std::uint32_t j = 0; j < g.num_vertices(); ++j) {
            const State to = g.vertex(j).translated(off);
            if (solver_.lower_bound(start_rel, to) <= bound &&
                !start_bound_->at_least(start_rel, to, bound * (1 + 1e-9) + 1e-12))
              start_candidates_.emplace_back(j, tile);
          }
        }
    start_edges_.assign(start_candidates_.size(), StartEdge{});
    auto solve_one = [&](std::size_t i) {
      StartEdge& se = start_edges_[i];
      se.vertex = start_candidates_[i].first;
      se.tile = start_candidates_[i].second;
      const State to = g.vertex(se.vertex).translated(g.tile_origin(se.tile));
      const BvpResult br = solver_.solve(start_rel, to, se.segment);
      if (br.ok() && br.cost <= bound) {
        se.cost = br.cost;
        se.speed = speed_bound(se.segment) * (1 + 1e-6) + 1e-9;
      }
    };
    if (opt_.parallel_start)
      tbb::parallel_for(std::size_t{0}, start_candidates_.size(), solve_one);
    else
      for (std::size_t i = 0; i < start_candidates_.size(); ++i) solve_one(i);
    stats.online_bvps += start_candidates_.size();
    std::size_t feasible = 0;
    for (const auto& se : start_edges_) feasible += std::isfinite(se.cost) ? 1 : 0;
    if (feasible > 0 || !std::isfinite(bound)) return feasible;
  }
  return 0;
}

PlanResult LatticePlanner::plan(const PlanRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult res;
  res.epsilon = opt_.epsilon;
  PlanStats& st = res.stats;
  auto finish = [&](PlanStatus s, std::string msg) { return finish_result(res, s, std::move(msg), t0); };
  visited_.clear();
  index_.clear();
  open_.clear();
  nodes_.clear();
  start_edges_.clear();
  std::vector<PolySegment> finals;
  std::vector<double> final_speeds;

  if (auto bad = check_request(req, dynamics(), st.collision_checks)) return finish(bad->first, bad->second);
  const OccupancyGrid& map = *req.map;
  const CollisionChecker checker(opt_.collision, req.clearance);
  const LatticeGraph& g = *graph_;
  const GoalRegion& goal = req.goal;
  const Limits& lim = dynamics().limits;
  const double rho = this->rho();
  const double eps = opt_.epsilon;
  anchor_ = req.start.pos();
  const VecX neg_anchor = -anchor_;
  const State start_rel = req.start.translated(neg_anchor);

  auto h_of = [&](const State& s) { return heuristic_cost(opt_.heuristic, s, goal, lim, rho); };
  auto over_checks = [&] {
    return work_units(st, req.budget.work_cost) > static_cast<double>(req.budget.collision_checks);
  };

  // Is the edge `eid` out of node `parent` free?
  auto edge_free = [&](std::uint32_t parent, std::uint32_t eid) {
    if (eid & kStartBit) {
      const StartEdge& se = start_edges_[eid & kIdMask];
      return checker.segment_free(map, se.segment, anchor_, se.speed, st.collision_checks);
    }
    if (eid & kFinalBit) {
      const VecX zero = VecX::Zero(g.dim());
      return checker.segment_free(map, finals[eid & kIdMask], zero, final_speeds[eid & kIdMask],
                                  st.collision_checks);
    }
    VecX off = g.tile_origin(nodes_[parent].tile);
    off += anchor_;
    return checker.segment_free(map, g.segment(eid), off, edge_speed_[eid], st.collision_checks);
  };

  // Offers a successor through edge `eid` of cost `c`; returns false when the work budget ran out.
  auto relax = [&](std::uint32_t parent, std::uint32_t eid, const SearchKey& key, std::uint32_t vertex,
                   const std::array<int, 3>& tile, double c) {
    bool inserted = false;
    const auto idx = index_.insert(key, static_cast<std::uint32_t>(nodes_.size()), inserted);
    if (inserted) {
      Node m;
      m.vertex = vertex;
      m.tile = tile;
      m.h = vertex == kNone ? 0.0 : h_of(node_state(m));
      nodes_.push_back(m);
    }
    Node& m = nodes_[idx];
    if (m.closed) return true;
    ++st.generated;
    const double g2 = nodes_[parent].g + c;
    if (!opt_.lazy) {
      if (g2 >= m.g) return true;
      if (!edge_free(parent, eid)) return !over_checks();
      if (over_checks()) return false;
      Node& mm = nodes_[idx];
      mm.g = g2;
      mm.parent = parent;
      mm.edge = eid;
      open_.push({g2 + eps * mm.h, g2, idx, parent, eid});
    } else {
      if (g2 < m.g) m.g = g2;  // best queued cost (not yet verified)
      open_.push({g2 + eps * m.h, g2, idx, parent, eid});
    }
    return true;
  };

  // Root.
  std::uint32_t root = 0;
  if (start_rel.max_abs_diff(g.vertex(0)) <= 1e-12) {
    bool ins = false;
    index_.insert(key_of(0, {0, 0, 0}), 0, ins);
    Node n;
    n.vertex = 0;
    n.g = 0;
    n.h = h_of(req.start);
    nodes_.push_back(n);
    open_.push({eps * n.h, 0.0, 0, kNone, kNone});
  } else {
    bool ins = false;
    index_.insert(kStartKey, 0, ins);
    Node n;
    n.vertex = kNone;
    n.g = 0;
    n.h = h_of(req.start);
    n.closed = true;
    nodes_.push_back(n);
    // Connecting the start counts as its expansion, so it needs one from the budget too.
    if (st.expansions >= req.budget.expansions) return finish(PlanStatus::budget_exhausted, "expansion budget exhausted");
    if (connect_start(start_rel, st) == 0)
      return finish(PlanStatus::no_path, "no online BVP connects the moving start to the lattice");
    if (over_checks()) return finish(PlanStatus::budget_exhausted, "work budget exhausted");
    ++st.expansions;
    for (std::size_t i = 0; i < start_edges_.size(); ++i) {
      const StartEdge& se = start_edges_[i];
      if (!std::isfinite(se.cost)) continue;
      if (!relax(root, kStartBit | static_cast<std::uint32_t>(i), key_of(se.vertex, se.tile), se.vertex, se.tile,
                 se.cost))
        return finish(PlanStatus::budget_exhausted, "work budget exhausted");
    }
  }
  std::uint32_t goal_node = kNone;

  while (!open_.empty()) {
    if (req.cancel && req.cancel->load(std::memory_order_relaxed))
      return finish(PlanStatus::cancelled, "cancelled");
    if (st.expansions >= req.budget.expansions) return finish(PlanStatus::budget_exhausted, "expansion budget exhausted");
    if (std::isfinite(req.budget.wall_ms) && elapsed_ms(t0) > req.budget.wall_ms)
      return finish(PlanStatus::budget_exhausted, "wall-clock budget exhausted");
    st.peak_workspace = std::max(st.peak_workspace, nodes_.size() + open_.size());
    const OpenEntry e = open_.pop();
    if (nodes_[e.node].closed) continue;
    if (!opt_.lazy && e.g > nodes_[e.node].g) continue;  // stale entry
    if (opt_.lazy && e.parent != kNone) {
      const bool free = edge_free(e.parent, e.edge);
      if (over_checks()) return finish(PlanStatus::budget_exhausted, "work budget exhausted");
      if (!free) continue;
      Node& n = nodes_[e.node];
      n.g = e.g;
      n.parent = e.parent;
      n.edge = e.edge;
    }
    const std::uint32_t ni = e.node;
    nodes_[ni].closed = true;
    if (ni == goal_node) break;
    ++st.expansions;
    const Node n = nodes_[ni];
    const State s = node_state(n);
    if (opt_.record_visited) visited_.push_back(s.pos());
    if (in_goal_region(s, goal)) {
      if (!goal.exact_final) {
        goal_node = ni;
        break;
      }
      PolySegment seg;
      ++st.online_bvps;
      const BvpResult br = solver_.solve(s, *goal.exact_final, seg);
      if (br.ok()) {
        const std::uint32_t fid = kFinalBit | static_cast<std::uint32_t>(finals.size());
        finals.push_back(seg);
        final_speeds.push_back(speed_bound(seg) * (1 + 1e-6) + 1e-9);
        const bool lazy = opt_.lazy;
        opt_.lazy = false;  // the final segment is always checked before it is queued
        const bool ok = relax(ni, fid, kGoalKey, kNone, {0, 0, 0}, br.cost);
        opt_.lazy = lazy;
        goal_node = index_.find(kGoalKey);
        if (!ok) return finish(PlanStatus::budget_exhausted, "work budget exhausted");
      }
    }
    const auto edges = g.out_edges(n.vertex);
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const LatticeEdge& le = edges[k];
      const std::array<int, 3> tile{n.tile[0] + le.tile[0], n.tile[1] + le.tile[1], n.tile[2] + le.tile[2]};
      const auto eid = static_cast<std::uint32_t>(g.edge_index(n.vertex, k));
      if (!relax(ni, eid, key_of(le.to, tile), le.to, tile, le.cost))
        return finish(PlanStatus::budget_exhausted, "work budget exhausted");
    }
  }
  if (goal_node == kNone || !nodes_[goal_node].closed)
    return finish(PlanStatus::no_path, "the open list is exhausted: no path within the lattice");

  // Reconstruct.
  std::vector<std::uint32_t> chain;
  for (std::uint32_t i = goal_node; nodes_[i].parent != kNone; i = nodes_[i].parent) chain.push_back(i);
  Trajectory traj;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const Node& n = nodes_[*it];
    const std::uint32_t eid = n.edge;
    if (eid & kStartBit) {
      traj.append(start_edges_[eid & kIdMask].segment.translated(anchor_));
    } else if (eid & kFinalBit) {
      traj.append(finals[eid & kIdMask]);
    } else {
      VecX off = g.tile_origin(nodes_[n.parent].tile);
      off += anchor_;
      traj.append(g.segment(eid).translated(off));
    }
  }
  if (traj.empty()) {
    // Start already in the goal region: a zero-length plan holding the start.
    PolySegment hold(g.dim(), g.dynamics().order, 0.0);
    for (int i = 0; i < g.dim(); ++i) hold.coeff(i, 0) = req.start(0, i);
    traj.append(hold);
  }
  res.trajectory = std::move(traj);
  res.cost = nodes_[goal_node].g;
  return finish(PlanStatus::solved, "solved");
}

}  // namespace canopy
