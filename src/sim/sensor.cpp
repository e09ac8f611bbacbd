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

std::uint64_t RangeSensor::update(const GroundTruth& ground_truth, OccupancyGrid& known, const VecX& position) const {
  const OccupancyGrid& truth = ground_truth.sensor_grid();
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
      changed += ground_truth.reveal_ray(known, position, dir, range);
    }
  } else {
    const int n = opt_.rays_3d;
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    for (int r = 0; r < n; ++r) {
      const double z = 1 - 2 * (r + 0.5) / n;
      const double rad = std::sqrt(std::max(0.0, 1 - z * z));
      const double th = golden * r;
      const double dir[3] = {rad * std::cos(th), rad * std::sin(th), z};
      changed += ground_truth.reveal_ray(known, position, dir, range);
    }
  }
  return changed;
}

}  // namespace canopy
