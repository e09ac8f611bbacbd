#pragma once
// Independent checks of a flown mission, for the simulation tests: they use the world's exact
// geometry and the flown samples, never the simulator's own verdicts (min_clearance, outcome).
#include <algorithm>
#include <cmath>

#include "canopy/map/world.hpp"
#include "canopy/sim/simulator.hpp"

namespace canopy::test {

struct FlightCheck {
  double min_sample_clearance = kInf;  ///< min over the flown samples of obstacle distance - radius [m]
  double worst_speed_excess = 0;       ///< max over samples and axes of |v_i| - vmax (<= 0 when within limits)
  double worst_accel_excess = 0;
  std::size_t samples = 0;
};

/// Checks every flown sample of `r` (up to the mission time) against the exact world and the
/// per-axis limits.
inline FlightCheck check_flight(const World& world, const SimResult& r, double radius, const Limits& limits) {
  FlightCheck c;
  for (const auto& s : r.trajectory) {
    if (s.t > r.mission_time + 1e-9) break;
    ++c.samples;
    c.min_sample_clearance = std::min(c.min_sample_clearance, obstacle_distance(world, VecX(s.state.pos())) - radius);
    for (int i = 0; i < s.state.dim(); ++i) {
      c.worst_speed_excess = std::max(c.worst_speed_excess, std::abs(s.state(1, i)) - limits.vmax);
      if (s.state.order() == 3) c.worst_accel_excess = std::max(c.worst_accel_excess, std::abs(s.state(2, i)) - limits.amax);
    }
  }
  return c;
}

}  // namespace canopy::test
