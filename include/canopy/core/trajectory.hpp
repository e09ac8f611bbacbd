#pragma once
/// @file A trajectory: polynomial segments flown one after the other.
#include <vector>

#include "canopy/core/polynomial.hpp"

namespace canopy {

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<PolySegment> segments) : segments_(std::move(segments)) {}

  /// Appends a segment (same dimension as the others; throws InvalidArgument otherwise).
  void append(const PolySegment& s);
  void clear() { segments_.clear(); }

  bool empty() const { return segments_.empty(); }
  size_t size() const { return segments_.size(); }
  int dim() const { return segments_.empty() ? 0 : segments_.front().dim(); }
  const std::vector<PolySegment>& segments() const { return segments_; }
  const PolySegment& operator[](size_t i) const { return segments_[i]; }

  /// Sum of segment durations.
  double duration() const;
  /// Derivative k at global time t, clamped to [0, duration()]; throws if empty.
  VecX eval(int k, double t) const;
  /// State (derivatives 0..order-1) at global time t, clamped.
  State state_at(double t, int order) const;

  /// Largest jump of derivatives 0..order-1 between consecutive segments (0 for < 2 segments).
  double max_discontinuity(int order) const;
  /// True when every junction is continuous in derivatives 0..order-1 within `tol`.
  bool is_continuous(int order, double tol = 1e-6) const { return max_discontinuity(order) <= tol; }
  /// max over segments and axes of |derivative k|.
  double max_abs(int k) const;
  /// Integral over the whole duration of |derivative k|^2 (summed over axes): the effort of
  /// the BVP cost for k = the system's order (jerk for q = 3). Exact for segments of up to 8
  /// coefficients (8-point Gauss-Legendre per segment).
  double effort(int k) const;
  /// Length of the path, by the polyline through positions at max(2, floor(duration / step))
  /// equal time steps (0 for an empty trajectory).
  double path_length(double step) const;

  /// The part on [t0, t1] of global time, as new segments re-parametrised from 0.
  Trajectory slice(double t0, double t1) const;

 private:
  /// Index of the segment containing global time t and the local time in it.
  std::pair<size_t, double> locate(double t) const;
  std::vector<PolySegment> segments_;
};

/// Re-expresses p(t) as q(s) = p(s + shift) (Taylor shift), so a segment can start mid-way.
PolySegment shift_segment(const PolySegment& s, double shift, double new_duration);

}  // namespace canopy
