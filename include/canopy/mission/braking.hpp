#pragma once
/// @file Braking (stopping) trajectories and trajectory safety checks for the mission loop.
///
/// The braking trajectory from a state brings every axis to rest independently (the limits
/// are per-axis boxes, so axes do not compete) with the time-optimal bang-zero-bang jerk
/// profile of that axis: jerk -J until the acceleration reaches -a_peak (a_peak = amax when
/// there is room for a constant-deceleration phase, otherwise sqrt(J |v| + a^2 / 2)), hold,
/// then jerk +J so that velocity and acceleration reach zero together (signs mirrored for
/// negative velocity). A state already decelerating too hard to stop that way first raises
/// its acceleration to zero (overshooting to a small opposite velocity) and then stops. For
/// q = 2 (acceleration input) each axis decelerates at amax. The per-axis phase switches are
/// merged into one piecewise-cubic trajectory; it ends at rest.
///
/// J is jmax, or 10 amax per second when jmax is unbounded (q = 3). The profile respects
/// |a| <= amax and |j| <= J by construction, and |v| <= vmax whenever the state can be
/// reached within the limits at all (the only velocity rise is v + a^2 / (2J) when a > 0).
#include <cstdint>

#include "canopy/core/state.hpp"
#include "canopy/core/trajectory.hpp"
#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

/// The braking trajectory from `s` (q = 2 or 3) under per-axis `limits` (amax finite; throws
/// InvalidArgument otherwise). Empty when `s` is already at rest.
Trajectory braking_trajectory(const State& s, const Limits& limits);

/// Jerk used by braking_trajectory for q = 3.
double braking_jerk(const Limits& limits);

/// Distance travelled (max over axes, per-axis) by the braking trajectory; for budgets of
/// look-ahead and sensor range.
double braking_distance(const State& s, const Limits& limits);

/// A segment of `duration` holding position p at rest (zero polynomial of `num_coeffs`).
PolySegment hold_segment(const VecX& p, double duration, int num_coeffs = 4);

/// True when every point of `t` is free on `map` (a planning map under its own policy),
/// sampled so that consecutive samples are at most `step` apart (step > 0); counts the point
/// queries into `checks` when given.
bool trajectory_free(const OccupancyGrid& map, const Trajectory& t, double step, std::uint64_t* checks = nullptr);

}  // namespace canopy
