#pragma once
/// @file Conservative collision checking of polynomial segments against a planning map.
///
/// The planner answers point queries on a *planning map*: the raw occupancy grid inflated
/// by `robot_radius + step / 2`, where a cell is marked occupied when the distance between
/// its box and the box of any blocked raw cell is below that radius (box-to-box gap, see
/// planning_map). A segment is sampled at times whose consecutive positions are at most
/// `step` apart (the time step is step / an upper bound of the speed on that segment).
///
/// Why this is conservative (docs/architecture.md, "Conservative collision checking"):
/// every point q of the curve lies within step/2 of a sample p; p lies in a free cell of the
/// planning map, whose box is at least robot_radius + step/2 from every blocked raw cell,
/// so q is at least robot_radius away from every blocked raw cell: a disc of the robot radius
/// at *any* point of the curve (not only at samples) overlaps no blocked cell. An independent
/// dense check at a quarter of the resolution therefore always passes.
#include <array>
#include <cstdint>

#include "canopy/core/polynomial.hpp"
#include "canopy/map/inflate.hpp"
#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

struct CollisionOptions {
  /// Largest distance between consecutive samples, as a fraction of the map resolution
  /// (default 0.5: a sample every half cell; the planning map then adds a quarter cell).
  double step_fraction = 0.5;
  /// Throws InvalidArgument unless 0 < step_fraction <= 1.
  void validate() const;
};

/// Sample spacing [m] on a map of resolution `resolution`.
inline double collision_step(double resolution, const CollisionOptions& o = {}) {
  return o.step_fraction * resolution;
}

/// The planning map of `raw` for a robot of radius `robot_radius` (>= 0):
/// inflate(raw, robot_radius + step/2) (canopy/map/inflate.hpp: a cell becomes occupied when
/// its box is closer than that radius to a blocked raw cell's box, or to the outside of the
/// map when outside_is_occupied). Same geometry and policy as `raw`. This is the map a
/// PlanRequest must carry for the plans to pass verify_plan() with the same robot radius.
/// Throws InvalidArgument for a negative or non-finite radius.
OccupancyGrid planning_map(const OccupancyGrid& raw, double robot_radius, const CollisionOptions& o = {});

/// Upper bound of the Euclidean speed |p'(t)| over a segment: sqrt(sum_i max|v_i|^2) from
/// the exact per-axis extrema of the velocity.
double speed_bound(const PolySegment& s);

/// Precomputed bounding spheres of a segment (in its own frame), a binary tree over its time
/// interval: node 0 covers [0, T], nodes 1-2 its halves, 3-6 its quarters. Each centre is the
/// curve point at the middle of its piece; each radius bounds the distance from it of every
/// point of the piece (sampled maximum plus the speed bound times half the sample spacing).
struct SegmentBounds {
  static constexpr int kNodes = 7;
  std::array<std::array<float, 3>, kNodes> center{};
  std::array<float, kNodes> radius{};
};
/// The bounds of `seg` with `speed` >= speed_bound(seg) (rounded outwards to float).
SegmentBounds bound_segment(const PolySegment& seg, double speed);

/// Point and segment queries on a planning map, counting every point query.
///
/// With a ClearanceField of the planning map, segment_free traces spheres: at a sample p
/// whose guaranteed free radius is R, the curve cannot reach a blocked cell before time
/// R / speed, so the next sample is taken there (or one ordinary step later when that is
/// further). Each sample is one point query. Conservative for the same reason as dense
/// sampling: every stretch of the curve between two samples either stays within R of the
/// first (so in unblocked cells), or is at most `step` long with both ends in free cells.
class CollisionChecker {
 public:
  /// `field`, when given, must have been built from the very map later passed to the
  /// queries (not owned).
  explicit CollisionChecker(CollisionOptions o = {}, const ClearanceField* field = nullptr);
  const ClearanceField* field() const { return field_; }
  const CollisionOptions& options() const { return opt_; }

  /// True when the point is free (one query).
  bool point_free(const OccupancyGrid& map, const VecX& p, std::uint64_t& checks) const {
    ++checks;
    return !map.blocked(p);
  }
  /// True when every sample of `seg` moved by `offset` is free. `speed` must bound |p'(t)| on
  /// the segment (speed_bound(seg) does). Samples at t = 0, dt, ..., T (T included), with
  /// speed * dt <= step; stops at the first blocked sample. Adds the queries to `checks`.
  bool segment_free(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset, double speed,
                    std::uint64_t& checks) const;
  /// The same guarantee as segment_free, cheaper with a clearance field: a piece whose bounding
  /// sphere lies within the guaranteed free radius at its centre (a point of the curve) is free
  /// with one query; a centre in a blocked cell ends the check; otherwise its halves are tried,
  /// and the smallest pieces are sphere-traced. Without a field it is segment_free.
  bool segment_free(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset, double speed,
                    const SegmentBounds& bounds, std::uint64_t& checks) const;
  /// Number of samples segment_free takes at most.
  std::uint64_t samples(const OccupancyGrid& map, const PolySegment& seg, double speed) const;

 private:
  bool segment_free_traced(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset, double speed,
                           std::uint64_t& checks) const;
  /// Sphere tracing of the piece [t0, t1] (both ends included).
  bool piece_free_traced(const OccupancyGrid& map, const PolySegment& seg, const VecX& offset, double speed, double t0,
                         double t1, std::uint64_t& checks) const;
  CollisionOptions opt_;
  const ClearanceField* field_ = nullptr;
};

}  // namespace canopy
