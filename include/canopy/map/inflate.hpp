#pragma once
/// @file Inflation of occupancy grids by a robot radius, with an exact Euclidean distance
/// transform (Felzenszwalb-Huttenlocher, separable, linear time per axis).
///
/// Semantics (conservative over whole cells). Cells are treated as closed boxes. For two cells
/// a and b, gap(a, b) = res * sqrt(sum_k max(0, |a_k - b_k| - 1)^2) is the smallest distance
/// between a point of a and a point of b (0 for the same or a touching cell). A cell c of
/// the result is
///   - occupied when c is occupied in the input, or some occupied input cell o has
///     gap(c, o) < radius, or (policy.outside_is_occupied) some cell outside the map does;
///   - otherwise unknown when c is unknown in the input, or (policy.unknown_is_occupied) some
///     unknown input cell u has gap(c, u) < radius;
///   - otherwise free.
/// So, under the grid's own policy, a point query `blocked(p)` on the result is true whenever
/// a disc/ball of `radius` centred at ANY point p of the cell reaches a blocked input cell
/// (or, with outside_is_occupied, leaves the map). Unknown cells stay distinguishable from
/// occupied ones: a mission that treats unknown as free clears `unknown_is_occupied` before
/// inflating (then unknown cells are not grown) or after (then grown unknown reads as free).
/// The result keeps the geometry (origin, resolution, size) and the policy of the input.
/// radius = 0 returns the input unchanged. Throws InvalidArgument for a negative or
/// non-finite radius.
#include <vector>

#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

OccupancyGrid inflate(const OccupancyGrid& grid, double radius);

/// Squared Euclidean distance transform on a 1D..3D integer lattice, in cells^2: for every
/// cell, the squared distance between cell centres to the nearest cell with seed[i] != 0
/// (kInf when there is none). size[k] = 1 for unused axes. Exposed for tests and for
/// clearance maps.
std::vector<double> squared_distance_transform(const std::vector<std::uint8_t>& seed, const CellIndex& size);

/// Clearance of every cell in metres: distance between cell centres to the nearest blocked
/// cell under the grid's policy (the outside counts when outside_is_occupied), x-fastest.
std::vector<double> clearance_map(const OccupancyGrid& grid);

/// A snapshot of a grid's free space as guaranteed radii, for collision checking by sphere
/// tracing. For a cell c that is not blocked (under the grid's policy) it stores
///   R(c) = min over blocked cells b of gap(c, b)   (and, with outside_is_occupied, the gap to
///          the outside of the map),
/// rounded down, so that every point within distance R(c) of ANY point of c lies in a cell
/// that is not blocked. Blocked cells store -1. Built in O(cells) (dilation + exact EDT). It
/// describes the grid as it was when built: rebuild it after changing the grid.
class ClearanceField {
 public:
  ClearanceField() = default;
  explicit ClearanceField(const OccupancyGrid& grid);
  /// -1 when p is blocked (or not finite, or outside a map whose outside is occupied); else
  /// the guaranteed free radius [m] around p (0 next to a blocked cell, and for points
  /// outside a map whose outside is free).
  double radius(const VecX& p) const;
  /// Whether this field was built from a grid of the same geometry as `grid` (dimension,
  /// origin, resolution, size); it cannot tell whether the cells still agree.
  bool matches(const OccupancyGrid& grid) const;
  std::size_t num_cells() const { return r_.size(); }

 private:
  OccupancyGrid geometry_;  // origin and resolution only (a 1-cell grid)
  CellIndex size_{0, 0, 1};
  bool outside_blocked_ = true;
  std::vector<float> r_;
};

}  // namespace canopy
