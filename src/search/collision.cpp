#include "canopy/search/collision.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <vector>

#include "canopy/map/inflate.hpp"

namespace canopy {

void CollisionOptions::validate() const {
  if (!(step_fraction > 0 && step_fraction <= 1))
    throw InvalidArgument(fmt::format("collision step_fraction must be in (0, 1], got {}", step_fraction));
}

OccupancyGrid planning_map(const OccupancyGrid& raw, double robot_radius, const CollisionOptions& o) {
  o.validate();
  if (!(robot_radius >= 0) || !std::isfinite(robot_radius))
    throw InvalidArgument(fmt::format("robot radius must be finite and >= 0, got {}", robot_radius));
  // inflate() marks a cell when its box is closer than the radius to a blocked cell's box
  // (box-to-box gap), which is the semantics the conservativeness argument needs.
  return inflate(raw, robot_radius + collision_step(raw.resolution(), o) / 2);
}

double speed_bound(const PolySegment& s) {
  double sum = 0;
  for (int i = 0; i < s.dim(); ++i) {
    const Extremum e = s.extrema(i, 1);
    const double m = e.max_abs();
    sum += m * m;
  }
  return std::sqrt(sum);
}

CollisionChecker::CollisionChecker(CollisionOptions o, const ClearanceField* field) : opt_(o), field_(field) {
  opt_.validate();
}

namespace {
inline void eval_position(const PolySegment& seg, double t, const VecX& offset, VecX& p) {
  const int nc = seg.num_coeffs();
  for (int i = 0; i < seg.dim(); ++i) {
    double v = seg.coeff(i, nc - 1);
    for (int c = nc - 2; c >= 0; --c) v = v * t + seg.coeff(i, c);
    p[i] = v + offset[i];
  }
}
}  // namespace

bool CollisionChecker::segment_free_traced(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset,
                                           double speed, std::uint64_t& checks) const {
  const double T = seg.duration();
  VecX p(seg.dim());
  // The end first (most often blocked when an edge runs into an obstacle).
  eval_position(seg, T, offset, p);
  ++checks;
  if (field_->radius(p) < 0) return false;
  if (!(T > 0) || !(speed > 0)) return true;
  const double step_t = collision_step(map.resolution(), opt_) / speed;
  double t = 0;
  while (true) {
    eval_position(seg, t, offset, p);
    ++checks;
    const double r = field_->radius(p);
    if (r < 0) return false;
    t += std::max(r / speed, step_t);
    if (t >= T) return true;  // the end is already known to be free
  }
}

std::uint64_t CollisionChecker::samples(const OccupancyGrid& map, const PolySegment& seg, double speed) const {
  const double step = collision_step(map.resolution(), opt_);
  const double T = seg.duration();
  if (!(T > 0) || !(speed > 0)) return 1;
  return static_cast<std::uint64_t>(std::ceil(speed * T / step)) + 1;
}

bool CollisionChecker::segment_free(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset,
                                    double speed, std::uint64_t& checks) const {
  if (field_ != nullptr) return segment_free_traced(map, seg, offset, speed, checks);
  const std::uint64_t n = samples(map, seg, speed);
  const double T = seg.duration();
  const int d = seg.dim();
  VecX p(d);
  if (n <= 1) {
    for (int i = 0; i < d; ++i) p[i] = seg.coeff(i, 0) + offset[i];
    ++checks;
    return !map.blocked(p);
  }
  const double dt = T / static_cast<double>(n - 1);
  const int nc = seg.num_coeffs();
  // Check the end first (most often blocked when an edge runs into an obstacle), then the rest.
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t idx = k == 0 ? n - 1 : k - 1;
    const double t = idx + 1 == n ? T : dt * static_cast<double>(idx);
    for (int i = 0; i < d; ++i) {
      double v = seg.coeff(i, nc - 1);
      for (int c = nc - 2; c >= 0; --c) v = v * t + seg.coeff(i, c);
      p[i] = v + offset[i];
    }
    ++checks;
    if (map.blocked(p)) return false;
  }
  return true;
}

}  // namespace canopy
