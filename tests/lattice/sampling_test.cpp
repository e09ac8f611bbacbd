#include "canopy/lattice/sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace canopy {
namespace {

TEST(ScrambledHalton, PointsInUnitCubeAndSeeded) {
  const ScrambledHalton a(6, 1), b(6, 1), c(6, 2);
  double x[6], y[6], z[6];
  int differ = 0;
  for (std::uint64_t i = 0; i < 500; ++i) {
    a.point(i, x);
    b.point(i, y);
    c.point(i, z);
    for (int j = 0; j < 6; ++j) {
      EXPECT_GE(x[j], 0.0);
      EXPECT_LT(x[j], 1.0);
      EXPECT_EQ(x[j], y[j]);
      if (x[j] != z[j]) ++differ;
    }
  }
  EXPECT_GT(differ, 2900);  // another seed gives other points
}

TEST(ScrambledHalton, OnePointPerElementaryInterval) {
  // Digit permutations keep the van der Corput stratification: the first b^k points of the
  // dimension with base b fall one into each interval [m b^-k, (m+1) b^-k).
  const ScrambledHalton h(4, 99);
  const int bases[4] = {2, 3, 5, 7};
  for (int j = 0; j < 4; ++j) {
    int n = 1;
    while (n * bases[j] <= 400) n *= bases[j];
    std::set<int> cells;
    double u[4];
    for (int i = 0; i < n; ++i) {
      h.point(static_cast<std::uint64_t>(i), u);
      cells.insert(static_cast<int>(std::floor(u[j] * n)));
    }
    EXPECT_EQ(static_cast<int>(cells.size()), n) << "base " << bases[j];
  }
}

TEST(ScrambledHalton, RejectsBadDimension) {
  EXPECT_THROW(ScrambledHalton(0, 1), InvalidArgument);
  EXPECT_THROW(ScrambledHalton(17, 1), InvalidArgument);
}

TEST(Splitmix, KnownSequence) {
  // Reference values of splitmix64 seeded with 0 (Vigna's published generator).
  std::uint64_t s = 0;
  EXPECT_EQ(splitmix64(s), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(s), 0x6E789E6AA1B965F4ull);
}

LatticeParams params2d(int order = 3, bool tiled = true) {
  LatticeParams p;
  p.dynamics.dim = 2;
  p.dynamics.order = order;
  p.dynamics.limits.vmax = 3;
  p.dynamics.limits.amax = 2;
  p.pmax = 2;
  p.tiled = tiled;
  return p;
}

TEST(StateFromUnit, MapsToTheStateBox) {
  const auto p = params2d();
  const double lo[6] = {0, 0, 0, 0, 0, 0};
  const double hi[6] = {1, 1, 1, 1, 1, 1};
  const double mid[6] = {0.5, 0.25, 0.75, 0.5, 1, 0};
  const State a = state_from_unit(p, lo), b = state_from_unit(p, hi), c = state_from_unit(p, mid);
  EXPECT_EQ(a.pos()[0], -2);
  EXPECT_EQ(a.vel()[1], -3);
  EXPECT_EQ(a.acc()[0], -2);
  EXPECT_EQ(b.pos()[1], 2);
  EXPECT_EQ(b.vel()[0], 3);
  EXPECT_EQ(b.acc()[1], 2);
  EXPECT_EQ(c.pos()[0], 0);
  EXPECT_EQ(c.pos()[1], -1);
  EXPECT_EQ(c.vel()[0], 1.5);
  EXPECT_EQ(c.vel()[1], 0);
  EXPECT_EQ(c.acc()[0], 2);
  EXPECT_EQ(c.acc()[1], -2);
}

TEST(RestAnchors, TileCentresNearestFirst) {
  const auto tiled = rest_anchors(params2d(3, true));
  ASSERT_EQ(tiled.size(), 9u);
  EXPECT_EQ(tiled[0].pos().norm(), 0.0);
  for (const auto& a : tiled) {
    EXPECT_EQ(a.vel().norm(), 0.0);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(a.pos()[i] == 0 || std::abs(a.pos()[i]) == 4);
  }
  EXPECT_EQ(rest_anchors(params2d(3, false)).size(), 1u);
}

TEST(Viability, RestIsViableRunawayIsNot) {
  const auto p = params2d();
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto anchors = rest_anchors(p);
  EXPECT_TRUE(is_viable(solver, p, anchors, State(2, 3)));
  // At the velocity limit and still accelerating outwards: every primitive leaving it breaks vmax.
  State runaway(2, 3);
  runaway.vel()[0] = 3;
  runaway.acc()[0] = 2;
  EXPECT_FALSE(is_viable(solver, p, anchors, runaway));
  State outside(2, 3);
  outside.vel()[1] = 3.5;
  EXPECT_FALSE(is_viable(solver, p, anchors, outside));
}

TEST(DenseSamples, ViableInTheBoxCountedAndDeterministic) {
  const auto p = params2d();
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto a = dense_samples(p, solver, 300, 5);
  const auto b = dense_samples(p, solver, 300, 5);
  ASSERT_EQ(a.states.size(), 300u);
  EXPECT_EQ(a.candidates, a.states.size() + a.excluded);
  EXPECT_GT(a.excluded, 0u);  // the box holds runaway states at q = 3
  const auto anchors = rest_anchors(p);
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.states[i], b.states[i]);
    EXPECT_TRUE(p.dynamics.admits(a.states[i]));
    EXPECT_LE(a.states[i].pos().cwiseAbs().maxCoeff(), 2.0);
    EXPECT_TRUE(is_viable(solver, p, anchors, a.states[i]));
  }
  // Prefix property: fewer samples are the first ones of the same sequence.
  const auto c = dense_samples(p, solver, 100, 5);
  for (std::size_t i = 0; i < c.states.size(); ++i) EXPECT_EQ(c.states[i], a.states[i]);
}

TEST(DenseSamples, QuadraticOrderHasNoAccelerationBlock) {
  const auto p = params2d(2);
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto s = dense_samples(p, solver, 50, 1);
  for (const auto& x : s.states) {
    EXPECT_EQ(x.order(), 2);
    EXPECT_EQ(x.acc().norm(), 0.0);
  }
}

}  // namespace
}  // namespace canopy
