// Braking trajectories: limits, rest at the end, known answers, and the safety check.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "canopy/core/error.hpp"
#include "canopy/mission/braking.hpp"
#include "canopy/search/collision.hpp"

namespace canopy {
namespace {

State random_reachable_state(int dim, const Limits& lim, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double J = braking_jerk(lim);
  State s(dim, 3);
  for (int i = 0; i < dim; ++i) {
    double v, a;
    do {
      v = lim.vmax * u(rng);
      a = lim.amax * u(rng);
    } while (std::abs(v + a * std::abs(a) / (2 * J)) > lim.vmax);  // can stay within vmax
    s(0, i) = 10 * u(rng);
    s(1, i) = v;
    s(2, i) = a;
  }
  return s;
}

TEST(Braking, RandomStatesStopWithinTheLimits) {
  std::mt19937_64 rng(3);
  const Limits lim{5.0, 4.0, 12.0};
  for (int trial = 0; trial < 2000; ++trial) {
    const int dim = 2 + trial % 2;
    const State s = random_reachable_state(dim, lim, rng);
    const Trajectory t = braking_trajectory(s, lim);
    ASSERT_FALSE(t.empty());
    EXPECT_LT(t.state_at(0, 3).max_abs_diff(s), 1e-9);
    EXPECT_TRUE(t.is_continuous(3, 1e-7)) << s.to_string();
    const State end = t.state_at(t.duration(), 3);
    for (int i = 0; i < dim; ++i) {
      EXPECT_LT(std::abs(end(1, i)), 1e-7) << s.to_string();
      EXPECT_LT(std::abs(end(2, i)), 1e-7) << s.to_string();
    }
    EXPECT_LE(t.max_abs(1), lim.vmax + 1e-7) << s.to_string();
    EXPECT_LE(t.max_abs(2), lim.amax + 1e-9) << s.to_string();
    EXPECT_LE(t.max_abs(3), lim.jmax + 1e-9) << s.to_string();
  }
}

TEST(Braking, KnownAnswers) {
  const Limits lim{5.0, 4.0, 12.0};
  State s(2, 3);
  s(1, 0) = 5.0;  // full speed along x, no acceleration: trapezoidal deceleration
  Trajectory t = braking_trajectory(s, lim);
  EXPECT_NEAR(t.duration(), 5.0 / 4.0 + 4.0 / 12.0, 1e-9);
  // Distance: v T / 2 for the symmetric profile.
  EXPECT_NEAR(t.eval(0, t.duration())[0], 5.0 * t.duration() / 2, 1e-9);
  EXPECT_NEAR(braking_distance(s, lim), 5.0 * t.duration() / 2, 1e-9);
  // Slow: no constant phase, a_peak = sqrt(J v).
  s(1, 0) = 0.5;
  t = braking_trajectory(s, lim);
  EXPECT_NEAR(t.duration(), 2 * std::sqrt(0.5 / 12.0), 1e-9);
  // At rest: nothing to do.
  EXPECT_TRUE(braking_trajectory(State(3, 3), lim).empty());
  // q = 2: constant deceleration at amax.
  State s2(2, 2);
  s2(1, 0) = 4.0;
  s2(1, 1) = -2.0;
  t = braking_trajectory(s2, lim);
  EXPECT_NEAR(t.duration(), 1.0, 1e-12);
  EXPECT_NEAR(t.eval(0, 1.0)[0], 2.0, 1e-12);
  EXPECT_NEAR(t.eval(0, 1.0)[1], -0.5, 1e-12);
  EXPECT_NEAR(t.eval(1, 1.0).norm(), 0.0, 1e-12);
  EXPECT_THROW(braking_trajectory(s, Limits{5.0, kInf, kInf}), InvalidArgument);
}

TEST(Braking, SafetyCheckIsConservative) {
  // A known map with random blocks and unknown cells (unknown counts as blocked); whenever the
  // check on its planning map (grown by half a sample step) says free, a much denser
  // independent check of the raw map (1 ms steps: 0.005 m at 5 m/s) finds nothing blocked.
  std::mt19937_64 rng(9);
  VecX origin = VecX::Constant(2, -15.0);
  OccupancyGrid map(2, origin, 0.1, {300, 300, 1}, Cell::free);
  std::uniform_int_distribution<int> cell(0, 299);
  for (int b = 0; b < 60; ++b) {
    const int x = cell(rng), y = cell(rng);
    const Cell v = b % 3 == 0 ? Cell::unknown : Cell::occupied;
    for (int i = x; i < std::min(300, x + 12); ++i)
      for (int j = y; j < std::min(300, y + 12); ++j) map.set({i, j, 0}, v);
  }
  const OccupancyGrid planning = planning_map(map, 0.0);
  const double step = collision_step(map.resolution());
  const Limits lim{5.0, 4.0, 12.0};
  int free_count = 0, blocked_count = 0;
  for (int trial = 0; trial < 400; ++trial) {
    State s = random_reachable_state(2, lim, rng);
    if (planning.blocked(VecX(s.pos()))) continue;
    const Trajectory t = braking_trajectory(s, lim);
    std::uint64_t checks = 0;
    const bool free = trajectory_free(planning, t, step, &checks);
    EXPECT_GT(checks, 0u);
    if (!free) {
      ++blocked_count;
      continue;
    }
    ++free_count;
    for (double tau = 0; tau <= t.duration(); tau += 1e-3) ASSERT_FALSE(map.blocked(t.eval(0, tau)));
  }
  EXPECT_GT(free_count, 50);
  EXPECT_GT(blocked_count, 5);
}

}  // namespace
}  // namespace canopy
