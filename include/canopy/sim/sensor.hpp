#pragma once
/// @file A range sensor with line of sight: rays from the robot through the ground truth's
/// sensor grid (map/ground_truth.hpp: a world's rasterisation, or a map itself) reveal cells
/// into the known map (free cells up to and including the first occupied cell, which is
/// revealed occupied), up to `range`.
///
/// Rays: in 2D, evenly spaced in angle, enough that neighbouring rays are at most half a cell
/// apart at full range (ceil(4 pi range / res)); in 3D, a Fibonacci sphere of `rays_3d`
/// directions. Each ray walks the cells it crosses exactly (Amanatides-Woo traversal,
/// GroundTruth::reveal_ray), so a cell is revealed only when the segment from the sensor to it
/// is free in the truth. Cells no ray reaches stay unknown, which the mission treats
/// conservatively.
#include <cstdint>

#include "canopy/map/ground_truth.hpp"
#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

struct SensorOptions {
  double range = 10.0;  ///< [m]
  int rays_3d = 20000;
  void validate() const;
};

class RangeSensor {
 public:
  explicit RangeSensor(SensorOptions options = {});
  const SensorOptions& options() const { return opt_; }

  /// Reveals what is visible from `position` in `truth` into `known` (the geometry of
  /// truth.sensor_grid(); throws InvalidArgument otherwise). Returns the number of cells that
  /// changed from unknown.
  std::uint64_t update(const GroundTruth& truth, OccupancyGrid& known, const VecX& position) const;

 private:
  SensorOptions opt_;
};

}  // namespace canopy
