#pragma once
/// @file A* over a minimum-dispersion lattice: exact (vertex, tile) states on a CSR graph,
/// anchored at the start position (a start at rest is vertex 0 of tile 0 exactly; a moving
/// start is connected by online BVPs, solved in parallel, to every vertex within a cost
/// bound), conservative collision checking (eager or lazy), goal region with an optional
/// exact final BVP segment, budget and cancellation.
#include <memory>
#include <optional>
#include <vector>

#include "canopy/bvp/bvp.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/graph.hpp"
#include "canopy/search/collision.hpp"
#include "canopy/search/heuristic.hpp"
#include "canopy/search/planner.hpp"
#include "canopy/search/workspace.hpp"

namespace canopy {

struct LatticePlannerOptions {
  double epsilon = 1.0;  ///< weighted A*: f = g + epsilon * h (>= 1; 1 is optimal)
  HeuristicKind heuristic = HeuristicKind::min_time;
  /// Lazy evaluation: an edge is collision-checked only when its end state is popped (a state
  /// may then be queued through several parents); eager checks every generated edge that
  /// improves its end state. Same plans either way. With dense sampling lazy asks 6-30x fewer
  /// point queries; with a clearance field (sphere tracing) queries are cheap and eager is
  /// 2.6-3.3x faster in wall time because its open list stays small (docs/results.md), so
  /// eager is the default.
  bool lazy = false;
  CollisionOptions collision;
  /// A moving start connects to every vertex (tile 0 and its neighbours) whose BVP cost is
  /// <= start_cost_factor * dispersion; when none is feasible the bound is multiplied by 4 once.
  double start_cost_factor = 2.0;
  bool parallel_start = true;  ///< solve the start BVPs with TBB
  bool record_visited = false;  ///< keep the positions of expanded states (for figures)
  /// Throws InvalidArgument for epsilon < 1, a bad factor or bad collision options.
  void validate() const;
};

class LatticePlanner final : public Planner {
 public:
  /// Throws InvalidArgument for a null or empty graph or bad options.
  explicit LatticePlanner(LatticeGraphPtr graph, LatticePlannerOptions options = {});

  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return "lattice"; }
  const Dynamics& dynamics() const override { return graph_->dynamics(); }
  double rho() const override { return graph_->params().rho; }

  const LatticeGraph& graph() const { return *graph_; }
  const LatticePlannerOptions& options() const { return opt_; }
  LatticePlannerOptions& options() { return opt_; }
  /// Positions of the states expanded by the last query (only with record_visited).
  const std::vector<VecX>& visited() const { return visited_; }

 private:
  struct Node {
    double g = kInf;
    double h = 0;
    std::uint32_t parent = KeyIndex::kNone;
    std::uint32_t edge = KeyIndex::kNone;
    std::uint32_t vertex = 0;  ///< kNone for the off-lattice start and the exact-goal node
    std::array<int, 3> tile{0, 0, 0};
    bool closed = false;
  };
  struct StartEdge {
    std::uint32_t vertex = 0;
    std::array<int, 3> tile{0, 0, 0};
    double cost = kInf;
    double speed = 0;
    PolySegment segment;
  };

  State node_state(const Node& n) const;
  SearchKey key_of(std::uint32_t vertex, const std::array<int, 3>& tile) const;
  std::size_t connect_start(const State& start_rel, PlanStats& stats);

  LatticeGraphPtr graph_;
  LatticePlannerOptions opt_;
  BvpSolver solver_;
  std::optional<CostBound> start_bound_;  ///< prunes the start's online BVPs (rigorous)
  std::vector<float> edge_speed_;  ///< speed bound of each CSR edge's polynomial

  // per-query workspace, reused
  KeyIndex index_;
  OpenList open_;
  std::vector<Node> nodes_;
  std::vector<StartEdge> start_edges_;
  std::vector<std::pair<std::uint32_t, std::array<int, 3>>> start_candidates_;
  PolySegment final_segment_;
  double final_speed_ = 0;
  std::vector<VecX> visited_;
  VecX anchor_;
};

}  // namespace canopy
