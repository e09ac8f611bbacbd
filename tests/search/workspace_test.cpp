#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "canopy/search/collision.hpp"
#include "canopy/search/heuristic.hpp"
#include "canopy/search/workspace.hpp"

using namespace canopy;

TEST(KeyIndex, BehavesLikeAMapAcrossGrowthAndClears) {
  KeyIndex idx;
  std::mt19937_64 rng(1);
  for (int round = 0; round < 3; ++round) {
    idx.clear();
    std::map<std::tuple<std::uint64_t, std::uint64_t, std::uint64_t>, std::uint32_t> ref;
    for (int i = 0; i < 20000; ++i) {
      const SearchKey k{rng() % 5000, rng() % 3, 7};
      bool ins = false;
      const auto v = idx.insert(k, static_cast<std::uint32_t>(i), ins);
      auto [it, fresh] = ref.emplace(std::make_tuple(k.a, k.b, k.c), static_cast<std::uint32_t>(i));
      EXPECT_EQ(ins, fresh);
      EXPECT_EQ(v, it->second);
    }
    EXPECT_EQ(idx.size(), ref.size());
    for (const auto& [k, v] : ref) EXPECT_EQ(idx.find({std::get<0>(k), std::get<1>(k), std::get<2>(k)}), v);
    EXPECT_EQ(idx.find({99999, 0, 0}), KeyIndex::kNone);
  }
  const auto cap = idx.capacity();
  idx.clear();
  EXPECT_EQ(idx.size(), 0u);
  EXPECT_EQ(idx.find({1, 1, 7}), KeyIndex::kNone);
  EXPECT_EQ(idx.capacity(), cap);  // storage kept
}

TEST(OpenList, PopsInOrderOfFThenDeeperG) {
  OpenList open;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 100);
  for (std::uint32_t i = 0; i < 1000; ++i) open.push({std::floor(u(rng)), u(rng), i, 0, 0});
  OpenEntry prev = open.pop();
  while (!open.empty()) {
    const OpenEntry e = open.pop();
    EXPECT_TRUE(prev.f < e.f || (prev.f == e.f && prev.g >= e.g));
    prev = e;
  }
}

TEST(Heuristic, MinTimeIsAtLeastDistanceAndExactInOneDimension) {
  EXPECT_DOUBLE_EQ(min_time_to_cover(10, 0, 2, kInf), 5.0);
  // from rest, amax 1, vmax 2: 2 s to reach 2 m/s over 2 m, then 8 m at 2 m/s
  EXPECT_DOUBLE_EQ(min_time_to_cover(10, 0, 2, 1), 6.0);
  // short: never reaches vmax: d = t^2 / 2
  EXPECT_NEAR(min_time_to_cover(0.5, 0, 2, 1), 1.0, 1e-12);
  // moving away at full speed: must reverse first
  EXPECT_GT(min_time_to_cover(1, -2, 2, 1), 4.0);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-5, 5), v(-2, 2);
  const Limits lim{2, 1, kInf};
  for (int i = 0; i < 1000; ++i) {
    State s(2, 3);
    s(0, 0) = u(rng);
    s(0, 1) = u(rng);
    s(1, 0) = v(rng);
    s(1, 1) = v(rng);
    GoalRegion g;
    g.position = VecX::Zero(2);
    g.tolerance = 0.5;
    EXPECT_GE(heuristic_cost(HeuristicKind::min_time, s, g, lim, 10),
              heuristic_cost(HeuristicKind::distance, s, g, lim, 10) - 1e-12);
  }
}

/// Smallest distance from the curve of `s` over [0, 1] (2001 instants) to the boxes of the
/// cells `occupied` of a grid at the origin with resolution `res` (exact point-to-box).
double min_gap(const PolySegment& s, const std::vector<CellIndex>& occupied, double res) {
  double best = kInf;
  for (int k = 0; k <= 2000; ++k) {
    const VecX q = s.eval(0, k / 2000.0);
    for (const CellIndex& cc : occupied) {
      double d2 = 0;
      for (int i = 0; i < 2; ++i) {
        const double b0 = cc[i] * res, b1 = b0 + res;
        const double e = std::max({b0 - q[i], 0.0, q[i] - b1});
        d2 += e * e;
      }
      best = std::min(best, std::sqrt(d2));
    }
  }
  return best;
}

/// A random 2D cubic over [0, 1]: per axis the constant term from `p`, the others from `coef`.
template <class Rng>
PolySegment random_cubic(Rng& rng, std::uniform_real_distribution<double>& p,
                         std::uniform_real_distribution<double>& coef) {
  PolySegment s(2, 4, 1.0);
  for (int i = 0; i < 2; ++i) {
    s.coeff(i, 0) = p(rng);
    s.coeff(i, 1) = coef(rng);
    s.coeff(i, 2) = coef(rng);
    s.coeff(i, 3) = coef(rng);
  }
  return s;
}

/// Every blocked cell of `g`.
std::vector<CellIndex> blocked_cells(const OccupancyGrid& g) {
  std::vector<CellIndex> out;
  for (std::size_t idx = 0; idx < g.num_cells(); ++idx)
    if (g.blocked(g.unlinear(idx))) out.push_back(g.unlinear(idx));
  return out;
}

TEST(Collision, PlanningMapIsConservativeForAnyPointOfASegment) {
  // A random segment is accepted by the checker only when every densely sampled point keeps
  // the robot disc off every occupied raw cell (exact point-to-box distance).
  std::mt19937 rng(11);
  VecX o = VecX::Zero(2);
  OccupancyGrid raw(2, o, 0.1, {60, 60, 1});
  std::uniform_int_distribution<int> c(0, 59);
  for (int k = 0; k < 40; ++k) raw.set({c(rng), c(rng), 0}, Cell::occupied);
  const double radius = 0.25;
  const OccupancyGrid map = planning_map(raw, radius);
  const CollisionChecker checker;
  const std::vector<CellIndex> occupied = blocked_cells(raw);
  std::uniform_real_distribution<double> p(0.5, 5.5), coef(-2, 2);
  int accepted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const PolySegment s = random_cubic(rng, p, coef);
    std::uint64_t checks = 0;
    if (!checker.segment_free(map, s, VecX::Zero(2), speed_bound(s), checks)) continue;
    ++accepted;
    EXPECT_GE(checks, 2u);
    ASSERT_GE(min_gap(s, occupied, 0.1), radius * (1 - 1e-9)) << "trial " << trial;
    if (accepted > 40) break;
  }
  EXPECT_GT(accepted, 10);
}

/// A 6 m x 6 m map at 0.1 m with 15 random blocked cells, for the collision-check comparisons.
static OccupancyGrid scattered_cells(std::mt19937_64& rng) {
  OccupancyGrid raw(2, VecX::Zero(2), 0.1, {60, 60, 1});
  std::uniform_int_distribution<int> c(0, 59);
  for (int k = 0; k < 15; ++k) raw.set({c(rng), c(rng), 0}, Cell::occupied);
  return raw;
}

// Sphere tracing on the clearance field keeps the dense-sampling guarantee: every segment it
// accepts keeps the robot's disc off every blocked raw cell at every instant (checked at 2000
// instants against all cells). It also agrees with dense sampling on most segments and asks
// far fewer point queries.
TEST(CollisionChecker, SphereTracingIsConservativeAndCheaper) {
  std::mt19937_64 rng(23);
  const OccupancyGrid raw = scattered_cells(rng);
  const double radius = 0.25;
  const OccupancyGrid map = planning_map(raw, radius);
  const ClearanceField field(map);
  const CollisionChecker dense, traced(CollisionOptions{}, &field);
  const std::vector<CellIndex> occupied = blocked_cells(raw);
  std::uniform_real_distribution<double> p(1.5, 4.5), coef(-1, 1);
  int accepted = 0, agree = 0, trials = 0;
  std::uint64_t dense_checks = 0, traced_checks = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const PolySegment s = random_cubic(rng, p, coef);
    const double speed = speed_bound(s) * (1 + 1e-6) + 1e-9;
    std::uint64_t cd = 0, ct = 0;
    const bool free_dense = dense.segment_free(map, s, VecX::Zero(2), speed, cd);
    const bool free_traced = traced.segment_free(map, s, VecX::Zero(2), speed, ct);
    ++trials;
    agree += free_dense == free_traced;
    if (free_dense && free_traced) dense_checks += cd, traced_checks += ct;
    if (!free_traced) continue;
    ++accepted;
    ASSERT_GE(min_gap(s, occupied, 0.1), radius * (1 - 1e-9)) << "trial " << trial;
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(agree, trials * 9 / 10);
  EXPECT_LT(traced_checks * 3, dense_checks) << traced_checks << " vs " << dense_checks;  // fewer queries
}

TEST(CollisionChecker, BoundingSpheresAreConservativeAndCheaperThanTracing) {
  // The same seeded maps and segments: whenever the bounding-sphere check accepts a segment,
  // the exact distance from the curve to every blocked raw cell is at least the robot radius;
  // it agrees with sphere tracing almost always and asks fewer point queries.
  std::mt19937_64 rng(29);
  const OccupancyGrid raw = scattered_cells(rng);
  const double radius = 0.25;
  const OccupancyGrid map = planning_map(raw, radius);
  const ClearanceField field(map);
  const CollisionChecker traced(CollisionOptions{}, &field);
  const std::vector<CellIndex> occupied = blocked_cells(raw);
  std::uniform_real_distribution<double> p(1.5, 4.5), coef(-1, 1);
  int accepted = 0, agree = 0;
  std::uint64_t traced_checks = 0, bounded_checks = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const PolySegment s = random_cubic(rng, p, coef);
    const double speed = speed_bound(s) * (1 + 1e-6) + 1e-9;
    const SegmentBounds b = bound_segment(s, speed);
    std::uint64_t ct = 0, cb = 0;
    const bool free_traced = traced.segment_free(map, s, VecX::Zero(2), speed, ct);
    const bool free_bounded = traced.segment_free(map, s, VecX::Zero(2), speed, b, cb);
    agree += free_traced == free_bounded;
    traced_checks += ct;
    bounded_checks += cb;
    if (!free_bounded) continue;
    ++accepted;
    ASSERT_GE(min_gap(s, occupied, 0.1), radius * (1 - 1e-9)) << "trial " << trial;
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(agree, 600 * 9 / 10);
  EXPECT_LT(bounded_checks, traced_checks);
  // Every bounding sphere contains its piece of the curve.
  for (int trial = 0; trial < 200; ++trial) {
    const PolySegment s = random_cubic(rng, p, coef);
    const SegmentBounds b = bound_segment(s, speed_bound(s) * (1 + 1e-6) + 1e-9);
    const double T = s.duration();
    for (int k = 0; k < SegmentBounds::kNodes; ++k) {
      const int level = k == 0 ? 0 : (k < 3 ? 1 : 2), first = (1 << level) - 1, pieces = 1 << level;
      const double t0 = T * (k - first) / pieces, t1 = T * (k - first + 1) / pieces;
      for (int i = 0; i <= 200; ++i) {
        const VecX q = s.eval(0, t0 + (t1 - t0) * i / 200);
        const double dx = q[0] - b.center[static_cast<std::size_t>(k)][0], dy = q[1] - b.center[static_cast<std::size_t>(k)][1];
        ASSERT_LE(std::sqrt(dx * dx + dy * dy), b.radius[static_cast<std::size_t>(k)]) << "trial " << trial << " node " << k;
      }
    }
  }
}
