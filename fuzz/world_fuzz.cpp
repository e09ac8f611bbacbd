// libFuzzer target: canopy world YAML (canopy::parse_world). An accepted world must validate,
// write and read back to the same text, rasterise (at a resolution giving a small grid) and
// answer distance and statistics queries; as ground truth, its raster (a grid ground truth)
// never puts an obstacle farther than the world does when every obstacle lies inside the
// bounds (the raster over-approximates them), and a collision in the world is one in the raster.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "canopy/map/ground_truth.hpp"
#include "canopy/map/world.hpp"
#include "fuzz_util.hpp"

namespace {

/// Every obstacle lies inside the world's (closed) bounds, by its bounding box. Only then is the
/// raster, which holds the obstacles' parts inside the bounds, a superset of the obstacles: a
/// trunk outside the bounds (the world accepts it) is nearer to a point than any cell.
bool obstacles_inside(const canopy::World& w) {
  auto within = [&](int k, double lo, double hi) { return lo >= w.lower[k] && hi <= w.upper[k]; };
  for (const auto& t : w.trees) {
    if (!within(0, t.x - t.radius, t.x + t.radius) || !within(1, t.y - t.radius, t.y + t.radius)) return false;
    if (w.dim == 3 && !t.full_height() && !within(2, t.z_min, t.z_max)) return false;
  }
  for (const auto& s : w.spheres)
    for (int k = 0; k < w.dim; ++k)
      if (!within(k, s.centre[k] - s.radius, s.centre[k] + s.radius)) return false;
  for (const auto& b : w.boxes)
    for (int k = 0; k < w.dim; ++k)
      if (!within(k, b.lower[k], b.upper[k])) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = canopy_fuzz::accepted(
      data, size, [](const std::string& text) { return canopy::parse_world(text, "fuzz.yaml"); });
  if (!parsed) return 0;
  canopy::World w = std::move(*parsed);
  try {
    w.validate();
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an accepted world does not validate", e.what());
  }
  const std::string yaml = canopy::world_to_yaml(w);
  std::string again;
  try {
    again = canopy::world_to_yaml(canopy::parse_world(yaml, "<written>"));
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("a written world does not read back", e.what());
  }
  if (again != yaml) canopy_fuzz::property_failed("world round trip", "text differs");

  double extent = 0;
  for (int k = 0; k < w.dim; ++k) extent = std::max(extent, w.upper[k] - w.lower[k]);
  const double res = extent / 32;
  if (std::isfinite(res) && res > 0) {
    try {
      const canopy::WorldGroundTruth truth(w, res);
      const canopy::GridGroundTruth grid(truth.sensor_grid());
      // Rounding of cell borders at the coordinates' scale.
      const double tol = 1e-9 * (extent + w.lower.norm() + w.upper.norm());
      if (obstacles_inside(w)) {
        for (double f : {0.0, 0.3, 0.5, 0.9}) {
          const canopy::VecX q = w.lower + f * (w.upper - w.lower);
          const double exact = truth.distance(q), cells = grid.distance(q);
          if (!(cells <= std::max(0.0, exact) + tol))
            canopy_fuzz::property_failed("the raster puts the nearest obstacle farther than the world", "");
          if (exact < 0.5 - tol && !grid.collides(q, 0.5))
            canopy_fuzz::property_failed("a collision in the world is free in its raster", "");
        }
      }
    } catch (const canopy::InvalidArgument&) {
    }
  }
  canopy::VecX p = w.lower;
  (void)canopy::obstacle_distance(w, p);
  (void)canopy::world_collides(w, p, 0.5);
  p = 0.5 * (w.lower + w.upper);
  (void)canopy::obstacle_distance(w, p);
  (void)canopy::world_collides(w, p, 0.5);
  (void)canopy::forest_stats(w);
  (void)canopy::forest_stats(w, w.lower[0], w.upper[0]);
  return 0;
}
