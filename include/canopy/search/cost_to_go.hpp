#pragma once
/// @file The lattice's free-space cost-to-go table (docs/architecture.md, "Heuristics"): exact
/// lattice costs in free space from every vertex copy near a goal to the goal ball, computed
/// once per lattice member, and a far-field bound glued to it, both admissible for queries into
/// a goal ball without an exact final state.
///
/// **Near field.** The lattice is translation-invariant by tiles, so the free-space cost from
/// state (vertex j, tile t) to a goal ball depends only on j, on the goal's tile relative to t
/// and on where the goal lies inside its tile. The tile is cut into `cells_per_tile`^d *goal
/// cells*; for each cell one backward Dijkstra over the reversed edges, seeded with every state
/// within `tolerance` of the cell's box (a superset of the states in the ball of any goal in
/// the cell), gives a lower bound on the free-space cost to every such goal. The Dijkstra stops
/// at `cost_limit`: states it has not settled by then cost at least that. The table keeps the
/// states within `radius_tiles` tiles (Chebyshev) of the goal's tile.
///
/// **Far field.** Outside the table, a potential bound per direction w (2D: `directions` evenly
/// spaced unit vectors; 3D: the 26 grid directions): Phi_w(j, delta) = kappa_w <w, delta> +
/// psi_w(j), delta = the goal cell's corner - position. kappa_w is the lattice's best cost per
/// metre along w: the largest rate at which no cycle has a negative sum of reduced costs
/// r_e = c_e - kappa_w <w, Delta_e> (a minimum-ratio cycle, by bisection from the edge-wise
/// ratio, each step certified by Bellman-Ford: a potential, or a cycle of its parent graph).
/// psi_w(i) = min(b(i), min_e r_e + psi_w(to_e)), b(i) the least H(u) - kappa_w <w, delta_u>
/// over the copies u of vertex i in the table's outer ring (where a path from outside enters
/// the table: an edge moves at most one tile per axis), solved by one Dijkstra on the
/// Johnson-reweighted costs. Then c_e >= Phi(from) - Phi(to) on every edge and Phi <= H where
/// paths enter the table, so a path from outside costs at least Phi at its start: admissible,
/// and consistent on every edge. Obstacles only remove edges, so both bounds hold on any map.
#include <array>
#include <cstdint>
#include <vector>

#include "canopy/lattice/graph.hpp"

namespace canopy {

struct CostToGoOptions {
  /// Goal-ball radius the table is built for [m]; queries with a radius <= it can use it.
  double tolerance = 1.0;
  int cells_per_tile = 4;  ///< goal cells per tile axis (the table holds cells_per_tile^d Dijkstras)
  /// Table states within this many tiles of the goal's tile; 0: automatic, 32 m in 2D
  /// (round(32 / (2 pmax)) tiles) and the least allowed in 3D, never below the least allowed.
  int radius_tiles = 0;
  /// Where each backward Dijkstra stops (cost units). 0: automatic, from 1.25 rho (radius_tiles + 1)
  /// 2 pmax / vmax, doubled (at most 4 times) while more than 5 % of the table is unsettled.
  double cost_limit = 0;
  int directions = 16;  ///< far-field directions in 2D (3D uses the 26 grid directions)
  /// Throws InvalidArgument for a non-positive tolerance, fewer than 1 cell, a negative radius,
  /// negative or NaN cost limit, fewer than 4 directions.
  void validate() const;
};

class CostToGoTable {
 public:
  /// Builds the table of `graph` (tiled; 2D or 3D) in parallel. Throws InvalidArgument for an
  /// untiled graph, bad options, or a table that would exceed 512 MB.
  CostToGoTable(const LatticeGraph& graph, CostToGoOptions options = {});

  /// One query's view of the table: the goal's tile and cell relative to the lattice anchor.
  struct Query {
    bool usable = false;
    std::array<int, 3> goal_tile{0, 0, 0};
    std::size_t cell = 0;
    std::array<double, 3> reference{0, 0, 0};  ///< the goal cell's low corner (anchor frame)
  };
  /// `goal_rel` = goal position - anchor. usable is false when the tolerance exceeds the table's
  /// or the dimension differs.
  Query prepare(const VecX& goal_rel, double tolerance) const;

  /// Lower bound on the free-space lattice cost from vertex `v` of tile `tile` (anchor frame)
  /// into the goal ball of a usable query; 0 for an unusable one.
  double bound(const Query& q, std::uint32_t v, const std::array<int, 3>& tile) const;
  /// True when (v, tile) lies in the near-field table of q (else bound() is the far field).
  bool in_table(const Query& q, const std::array<int, 3>& tile) const;

  const CostToGoOptions& options() const { return opt_; }
  double cost_limit() const { return limit_; }
  std::size_t bytes() const { return (near_.size() + psi_.size()) * sizeof(float); }
  double build_ms() const { return build_ms_; }
  /// States settled by all the backward Dijkstras together (the build's work).
  std::uint64_t settled() const { return settled_; }
  std::size_t num_cells() const { return cells_; }
  /// Fraction of the near-field entries only bounded by the cost limit (not settled).
  double unsettled_fraction() const { return unsettled_; }
  std::size_t num_directions() const { return dirs_.size(); }

 private:
  CostToGoOptions opt_;
  int dim_ = 2;
  std::size_t n_ = 0;       ///< vertices
  double period_ = 0;       ///< tile period 2 pmax
  std::size_t tiles_ = 0;   ///< (2 radius_tiles + 1)^dim
  std::size_t cells_ = 0;   ///< cells_per_tile^dim
  double limit_ = 0;
  std::vector<float> near_;  ///< [cell][table tile][vertex]
  std::vector<std::array<double, 3>> dirs_;
  std::vector<double> kappa_;  ///< per direction
  std::vector<float> psi_;   ///< [cell][direction][vertex]
  std::vector<std::array<double, 3>> vpos_;  ///< vertex positions (tile 0)
  double build_ms_ = 0;
  std::uint64_t settled_ = 0;
  double unsettled_ = 0;
};

}  // namespace canopy
