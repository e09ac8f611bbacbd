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
  // The whole segment is its one piece: the end first (most often blocked when an edge runs
  // into an obstacle), then sphere tracing from the start.
  return piece_free_traced(map, seg, offset, speed, 0.0, seg.duration(), checks);
}

bool CollisionChecker::piece_free_traced(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset,
                                         double speed, double t0, double t1, std::uint64_t& checks) const {
  VecX p(seg.dim());
  eval_position(seg, t1, offset, p);
  ++checks;
  if (field_->radius(p) < 0) return false;
  if (!(t1 > t0) || !(speed > 0)) return true;
  const double step_t = collision_step(map.resolution(), opt_) / speed;
  double t = t0;
  while (true) {
    eval_position(seg, t, offset, p);
    ++checks;
    const double r = field_->radius(p);
    if (r < 0) return false;
    t += std::max(r / speed, step_t);
    if (t >= t1) return true;
  }
}

SegmentBounds bound_segment(const PolySegment& seg, double speed) {
  SegmentBounds b;
  const double T = seg.duration();
  const VecX zero = VecX::Zero(seg.dim());
  VecX p(seg.dim()), c(seg.dim());
  constexpr int kSamples = 16;
  for (int k = 0; k < SegmentBounds::kNodes; ++k) {
    const int level = k == 0 ? 0 : (k < 3 ? 1 : 2);
    const int first = (1 << level) - 1, pieces = 1 << level;
    const double t0 = T * (k - first) / pieces, t1 = T * (k - first + 1) / pieces;
    eval_position(seg, 0.5 * (t0 + t1), zero, c);
    double r = 0;
    for (int s = 0; s <= kSamples; ++s) {
      eval_position(seg, t0 + (t1 - t0) * s / kSamples, zero, p);
      double d2 = 0;  // explicit loop: Eigen's vectorised norm trips g++ 12's -Warray-bounds
      for (int i = 0; i < seg.dim(); ++i) d2 += (p[i] - c[i]) * (p[i] - c[i]);
      r = std::max(r, std::sqrt(d2));
    }
    r += speed * (t1 - t0) / kSamples / 2;  // any point lies within this of a sample
    for (int i = 0; i < seg.dim(); ++i) b.center[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = static_cast<float>(c[i]);
    b.radius[static_cast<std::size_t>(k)] = static_cast<float>(r * (1 + 1e-6) + 1e-6);  // rounded outwards
  }
  return b;
}

bool CollisionChecker::segment_free(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset, double speed,
                                    const SegmentBounds& b, std::uint64_t& checks) const {
  if (field_ == nullptr) return segment_free(map, seg, offset, speed, checks);
  const double T = seg.duration();
  const int d = seg.dim();
  VecX c(d);
  // Depth-first over the tree; the leaves (quarters) are sphere-traced.
  struct Item {
    int node;
    double t0, t1;
  };
  // The end first: an edge that runs into an obstacle most often ends in it.
  VecX e(d);
  eval_position(seg, T, offset, e);
  ++checks;
  if (field_->radius(e) < 0) return false;
  std::array<Item, SegmentBounds::kNodes> stack{};
  int top = 0;
  stack[top++] = {0, 0.0, T};
  while (top > 0) {
    const Item it = stack[--top];
    const auto k = static_cast<std::size_t>(it.node);
    for (int i = 0; i < d; ++i) c[i] = static_cast<double>(b.center[k][static_cast<std::size_t>(i)]) + offset[i];
    ++checks;
    const double r = field_->radius(c);
    if (r < 0) return false;  // the centre is a point of the curve
    if (r >= static_cast<double>(b.radius[k])) continue;
    if (it.node >= 3) {
      if (!piece_free_traced(map, seg, offset, speed, it.t0, it.t1, checks)) return false;
      continue;
    }
    const double tm = 0.5 * (it.t0 + it.t1);
    stack[top++] = {2 * it.node + 2, tm, it.t1};
    stack[top++] = {2 * it.node + 1, it.t0, tm};
  }
  return true;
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
