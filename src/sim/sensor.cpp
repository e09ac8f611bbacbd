#include "canopy/sim/sensor.hpp"

#include <cmath>
#include <numbers>

#include "canopy/core/error.hpp"

namespace canopy {

void SensorOptions::validate() const {
  if (!(range > 0) || !std::isfinite(range)) throw InvalidArgument("sensor: range must be positive");
  if (rays_3d < 1) throw InvalidArgument("sensor: rays_3d must be >= 1");
}

RangeSensor::RangeSensor(SensorOptions options) : opt_(options) { opt_.validate(); }

namespace {

/// Walks the cells crossed by the ray from p along unit direction dir up to `range`.
std::uint64_t cast(const OccupancyGrid& truth, OccupancyGrid& known, const VecX& p, const double* dir, double range) {
  const int d = truth.dim();
  const double res = truth.resolution();
  CellIndex c = truth.cell_of(p);
  int step[3] = {0, 0, 0};
  double t_max[3] = {kInf, kInf, kInf}, t_delta[3] = {kInf, kInf, kInf};
  for (int a = 0; a < d; ++a) {
    if (dir[a] > 0) {
      step[a] = 1;
      const double boundary = truth.origin()[a] + (c[a] + 1) * res;
      t_max[a] = (boundary - p[a]) / dir[a];
      t_delta[a] = res / dir[a];
    } else if (dir[a] < 0) {
      step[a] = -1;
      const double boundary = truth.origin()[a] + c[a] * res;
      t_max[a] = (boundary - p[a]) / dir[a];
      t_delta[a] = -res / dir[a];
    }
  }
  std::uint64_t changed = 0;
  double t = 0;
  while (t <= range) {
    if (!truth.in_bounds(c)) break;
    const Cell truth_cell = truth.at(c);
    const Cell value = truth_cell == Cell::occupied ? Cell::occupied : Cell::free;
    if (known.at(c) == Cell::unknown) {
      known.set(c, value);
      ++changed;
    }
    if (value == Cell::occupied) break;
    int axis = 0;
    for (int a = 1; a < d; ++a)
      if (t_max[a] < t_max[axis]) axis = a;
    t = t_max[axis];
    c[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
  return changed;
}

}  // namespace

std::uint64_t RangeSensor::update(const OccupancyGrid& truth, OccupancyGrid& known, const VecX& position) const {
  if (truth.dim() != known.dim() || truth.size() != known.size() || truth.resolution() != known.resolution() ||
      truth.origin() != known.origin())
    throw InvalidArgument("sensor: known map and truth differ in geometry");
  if (position.size() != truth.dim() || !position.allFinite()) throw InvalidArgument("sensor: bad position");
  std::uint64_t changed = 0;
  const double range = opt_.range;
  if (truth.dim() == 2) {
    const int rays = static_cast<int>(std::ceil(4 * std::numbers::pi * range / truth.resolution()));
    for (int r = 0; r < rays; ++r) {
      const double th = 2 * std::numbers::pi * (r + 0.5) / rays;
      const double dir[3] = {std::cos(th), std::sin(th), 0};
      changed += cast(truth, known, position, dir, range);
    }
  } else {
    const int n = opt_.rays_3d;
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    for (int r = 0; r < n; ++r) {
      const double z = 1 - 2 * (r + 0.5) / n;
      const double rad = std::sqrt(std::max(0.0, 1 - z * z));
      const double th = golden * r;
      const double dir[3] = {rad * std::cos(th), rad * std::sin(th), z};
      changed += cast(truth, known, position, dir, range);
    }
  }
  return changed;
}

}  // namespace canopy
