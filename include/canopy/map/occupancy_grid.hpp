#pragma once
/// @file Occupancy grids in 2D and 3D.
///
/// Cell (i, j, k) covers [origin + i*res, origin + (i+1)*res) on each axis (half-open), so
/// cell_of(p) = floor((p - origin) / res) exactly, negative indices being outside. Storage is
/// x-fastest (index = i + nx * (j + ny * k)), as in the MPL / JPS YAML format.
#include <array>
#include <cstdint>
#include <vector>

#include "canopy/core/state.hpp"

namespace canopy {

enum class Cell : std::uint8_t { free = 0, occupied = 1, unknown = 2 };

/// How queries treat unknown cells and the outside of the map (default: both occupied).
struct OccupancyPolicy {
  bool unknown_is_occupied = true;
  bool outside_is_occupied = true;
};

using CellIndex = std::array<int, 3>;  ///< unused axes are 0

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// Throws InvalidArgument for dim not in {2, 3}, resolution <= 0 or a non-positive size.
  OccupancyGrid(int dim, const VecX& origin, double resolution, CellIndex size, Cell fill = Cell::free);

  int dim() const { return dim_; }
  const VecX& origin() const { return origin_; }
  double resolution() const { return res_; }
  const CellIndex& size() const { return size_; }
  std::size_t num_cells() const { return cells_.size(); }
  /// origin + size * resolution.
  VecX upper() const;

  OccupancyPolicy& policy() { return policy_; }
  const OccupancyPolicy& policy() const { return policy_; }

  CellIndex cell_of(const VecX& p) const;
  VecX cell_center(const CellIndex& c) const;
  bool in_bounds(const CellIndex& c) const;
  std::size_t linear(const CellIndex& c) const;
  CellIndex unlinear(std::size_t index) const;

  Cell at(const CellIndex& c) const { return static_cast<Cell>(cells_[linear(c)]); }
  void set(const CellIndex& c, Cell v) { cells_[linear(c)] = static_cast<std::uint8_t>(v); }
  /// Raw cells (values of Cell), x-fastest.
  const std::vector<std::uint8_t>& cells() const { return cells_; }
  std::vector<std::uint8_t>& cells() { return cells_; }

  /// Whether a cell blocks under the grid's policy (outside cells too).
  bool blocked(const CellIndex& c) const {
    if (!in_bounds(c)) return policy_.outside_is_occupied;
    const auto v = static_cast<Cell>(cells_[linear(c)]);
    return v == Cell::occupied || (v == Cell::unknown && policy_.unknown_is_occupied);
  }
  /// Point query: blocked(cell_of(p)). On an inflated grid this answers "is a robot centred
  /// at p in collision". A non-finite p is blocked.
  bool blocked(const VecX& p) const;

  /// Fraction of cells that are occupied / unknown.
  double occupied_fraction() const;
  double unknown_fraction() const;

 private:
  int dim_ = 2;
  VecX origin_ = VecX::Zero(2);
  double res_ = 1.0;
  CellIndex size_{0, 0, 1};
  OccupancyPolicy policy_;
  std::vector<std::uint8_t> cells_;
};

}  // namespace canopy
