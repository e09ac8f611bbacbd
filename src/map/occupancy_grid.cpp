#include "canopy/map/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace canopy {

OccupancyGrid::OccupancyGrid(int dim, const VecX& origin, double resolution, CellIndex size, Cell fill)
    : dim_(dim), origin_(origin), res_(resolution), size_(size) {
  if (dim != 2 && dim != 3) throw InvalidArgument(fmt::format("grid dimension must be 2 or 3, got {}", dim));
  if (origin.size() != dim) throw InvalidArgument(fmt::format("grid origin has {} values, dimension is {}", origin.size(), dim));
  if (!origin.allFinite()) throw InvalidArgument("grid origin is not finite");
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw InvalidArgument(fmt::format("grid resolution must be positive, got {}", resolution));
  if (dim == 2) size_[2] = 1;
  std::size_t n = 1;
  for (int i = 0; i < 3; ++i) {
    if (size_[i] <= 0) throw InvalidArgument(fmt::format("grid size on axis {} must be positive, got {}", i, size_[i]));
    n *= static_cast<std::size_t>(size_[i]);
  }
  if (n > (std::size_t{1} << 34)) throw InvalidArgument(fmt::format("grid of {} cells is too large", n));
  cells_.assign(n, static_cast<std::uint8_t>(fill));
}

VecX OccupancyGrid::upper() const {
  VecX u = origin_;
  for (int i = 0; i < dim_; ++i) u[i] += size_[i] * res_;
  return u;
}

CellIndex OccupancyGrid::cell_of(const VecX& p) const {
  CellIndex c{0, 0, 0};
  for (int i = 0; i < dim_; ++i) {
    const double f = std::floor((p[i] - origin_[i]) / res_);
    c[i] = static_cast<int>(std::clamp(f, -2.0e9, 2.0e9));
  }
  return c;
}

VecX OccupancyGrid::cell_center(const CellIndex& c) const {
  VecX p(dim_);
  for (int i = 0; i < dim_; ++i) p[i] = origin_[i] + (c[i] + 0.5) * res_;
  return p;
}

bool OccupancyGrid::in_bounds(const CellIndex& c) const {
  for (int i = 0; i < dim_; ++i)
    if (c[i] < 0 || c[i] >= size_[i]) return false;
  return dim_ == 3 || c[2] == 0;
}

std::size_t OccupancyGrid::linear(const CellIndex& c) const {
  return static_cast<std::size_t>(c[0]) +
         static_cast<std::size_t>(size_[0]) * (static_cast<std::size_t>(c[1]) + static_cast<std::size_t>(size_[1]) * c[2]);
}

CellIndex OccupancyGrid::unlinear(std::size_t index) const {
  CellIndex c{0, 0, 0};
  c[0] = static_cast<int>(index % size_[0]);
  index /= size_[0];
  c[1] = static_cast<int>(index % size_[1]);
  c[2] = static_cast<int>(index / size_[1]);
  return c;
}

bool OccupancyGrid::blocked(const VecX& p) const {
  if (p.size() != dim_ || !p.allFinite()) return true;
  return blocked(cell_of(p));
}

double OccupancyGrid::occupied_fraction() const {
  if (cells_.empty()) return 0;
  return static_cast<double>(std::count(cells_.begin(), cells_.end(), static_cast<std::uint8_t>(Cell::occupied))) /
         static_cast<double>(cells_.size());
}

double OccupancyGrid::unknown_fraction() const {
  if (cells_.empty()) return 0;
  return static_cast<double>(std::count(cells_.begin(), cells_.end(), static_cast<std::uint8_t>(Cell::unknown))) /
         static_cast<double>(cells_.size());
}

}  // namespace canopy
