#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "canopy/core/polynomial.hpp"
#include "canopy/core/trajectory.hpp"

using namespace canopy;

namespace {
// Coefficients (ascending) of prod (t - r_i) * lead.
std::vector<double> from_roots(const std::vector<double>& roots, double lead) {
  std::vector<double> c{lead};
  for (double r : roots) {
    std::vector<double> n(c.size() + 1, 0.0);
    for (size_t k = 0; k < c.size(); ++k) {
      n[k + 1] += c[k];
      n[k] -= r * c[k];
    }
    c = n;
  }
  return c;
}
}  // namespace

TEST(Polynomial, EvalAndDerivative) {
  const std::vector<double> c{1, -2, 3, 0.5};  // 1 - 2t + 3t^2 + 0.5t^3
  EXPECT_DOUBLE_EQ(poly_eval(c, 2.0), 1 - 4 + 12 + 4);
  EXPECT_DOUBLE_EQ(poly_eval_derivative(c, 1, 2.0), -2 + 12 + 6);
  EXPECT_DOUBLE_EQ(poly_eval_derivative(c, 2, 2.0), 6 + 6);
  EXPECT_DOUBLE_EQ(poly_eval_derivative(c, 3, 2.0), 3);
  EXPECT_DOUBLE_EQ(poly_eval_derivative(c, 4, 2.0), 0);
}

TEST(Polynomial, RealRootsOfRandomProductsAreFound) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-5, 5);
  std::uniform_int_distribution<int> deg(1, 7);
  for (int trial = 0; trial < 10000; ++trial) {
    const int n = deg(rng);
    std::vector<double> roots(n);
    for (auto& r : roots) r = u(rng);
    std::sort(roots.begin(), roots.end());
    // keep roots separated so the test is about finding them, not about conditioning
    bool separated = true;
    for (int i = 1; i < n; ++i) separated &= roots[i] - roots[i - 1] > 1e-2;
    if (!separated) continue;
    const auto c = from_roots(roots, u(rng) > 0 ? 1.5 : -0.7);
    double out[16];
    const int found = real_roots(c, -5.0, 5.0, out);
    ASSERT_EQ(found, n) << "trial " << trial;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(out[i], roots[i], 1e-7) << "trial " << trial;
  }
}

TEST(Polynomial, RootsOutsideTheIntervalAreIgnoredAndDoubleRootsReported) {
  double out[16];
  EXPECT_EQ(real_roots(from_roots({-3, 1, 4}, 1), 0, 2, out), 1);
  EXPECT_NEAR(out[0], 1.0, 1e-12);
  EXPECT_EQ(real_roots(from_roots({2, 2}, 1), 0, 5, out), 1);  // (t-2)^2
  EXPECT_NEAR(out[0], 2.0, 1e-9);
  const std::vector<double> no_real{1, 0, 1};  // 1 + t^2
  EXPECT_EQ(real_roots(no_real, -10, 10, out), 0);
  const std::vector<double> zero{0, 0, 0};
  EXPECT_EQ(real_roots(zero, -1, 1, out), 0);
}

TEST(Polynomial, ExtremaMatchDenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> c(6);
    for (auto& x : c) x = u(rng);
    const double T = 0.1 + std::abs(u(rng));
    const Extremum e = poly_extrema(c, 0, T);
    double mn = 1e300, mx = -1e300;
    for (int i = 0; i <= 4000; ++i) {
      const double v = poly_eval(c, T * i / 4000.0);
      mn = std::min(mn, v);
      mx = std::max(mx, v);
    }
    EXPECT_LE(e.min, mn + 1e-12);
    EXPECT_GE(e.max, mx - 1e-12);
    EXPECT_NEAR(e.min, mn, 1e-4 * (1 + std::abs(mn)));
    EXPECT_NEAR(e.max, mx, 1e-4 * (1 + std::abs(mx)));
  }
}

TEST(PolySegment, EvaluatesDerivativesAndState) {
  PolySegment s(2, 4, 2.0);
  s.coeff(0, 3) = 1.0;  // x = t^3
  s.coeff(1, 1) = 2.0;  // y = 2t
  EXPECT_DOUBLE_EQ(s.eval(0, 0, 2.0), 8.0);
  EXPECT_DOUBLE_EQ(s.eval(0, 1, 2.0), 12.0);
  EXPECT_DOUBLE_EQ(s.eval(0, 2, 2.0), 12.0);
  EXPECT_DOUBLE_EQ(s.eval(1, 1, 1.0), 2.0);
  const State st = s.state_at(1.0, 3);
  EXPECT_DOUBLE_EQ(st(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(st(1, 0), 3.0);
  EXPECT_DOUBLE_EQ(st(2, 0), 6.0);
  EXPECT_DOUBLE_EQ(s.max_abs(1), 12.0);  // velocity of x peaks at t = T
  EXPECT_THROW(PolySegment(4, 3, 1.0), InvalidArgument);
  EXPECT_THROW(PolySegment(2, 9, 1.0), InvalidArgument);
}

TEST(Trajectory, ContinuityAndSlicing) {
  PolySegment a(2, 3, 1.0);
  a.coeff(0, 2) = 1.0;  // x = t^2 on [0,1]: ends at x=1, v=2
  PolySegment b(2, 3, 1.0);
  b.coeff(0, 0) = 1.0;
  b.coeff(0, 1) = 2.0;  // x = 1 + 2t: continuous in p and v, not a
  Trajectory traj({a, b});
  EXPECT_NEAR(traj.max_discontinuity(2), 0.0, 1e-15);
  EXPECT_NEAR(traj.max_discontinuity(3), 2.0, 1e-15);
  EXPECT_DOUBLE_EQ(traj.duration(), 2.0);
  EXPECT_DOUBLE_EQ(traj.eval(0, 1.5)[0], 2.0);
  const Trajectory part = traj.slice(0.5, 1.5);
  EXPECT_NEAR(part.duration(), 1.0, 1e-15);
  for (double t = 0; t <= 1.0; t += 0.05)
    EXPECT_NEAR(part.eval(0, t)[0], traj.eval(0, 0.5 + t)[0], 1e-12);
  EXPECT_TRUE(part.is_continuous(2));
}

// Path length: exact on a straight run (x = t^2 then x = 1 + 2t: 3 m in x), and a quarter
// circle of radius 2 approaches pi, and coarse steps cut its corners.
TEST(Trajectory, PathLength) {
  PolySegment a(2, 3, 1.0);
  a.coeff(0, 2) = 1.0;
  PolySegment b(2, 3, 1.0);
  b.coeff(0, 0) = 1.0;
  b.coeff(0, 1) = 2.0;
  EXPECT_NEAR(Trajectory({a, b}).path_length(0.1), 3.0, 1e-12);
  EXPECT_EQ(Trajectory().path_length(0.1), 0.0);
  // (2 cos s, 2 sin s) for s in [0, pi/2], by its Taylor polynomials (8 coefficients).
  PolySegment arc(2, 8, M_PI / 2);
  const double f[8] = {1, 1, 2, 6, 24, 120, 720, 5040};
  for (int k = 0; k < 8; ++k) {
    const double c = (k % 4 == 0 ? 1 : k % 4 == 2 ? -1 : 0) / f[k], sn = (k % 4 == 1 ? 1 : k % 4 == 3 ? -1 : 0) / f[k];
    arc.coeff(0, k) = 2 * c;
    arc.coeff(1, k) = 2 * sn;
  }
  const double len = Trajectory({arc}).path_length(0.001);
  EXPECT_NEAR(len, M_PI, 5e-3);  // the Taylor polynomials' own error is about 2e-3 at pi/2
  EXPECT_LT(Trajectory({arc}).path_length(M_PI / 4), len);  // two chords: shorter
}

TEST(State, ConstructionLimitsAndErrors) {
  State s(3, 3);
  s.vel() << 1, -2, 0.5;
  Dynamics dyn{3, 3, Limits{2.0, 3.0, kInf}};
  EXPECT_TRUE(dyn.admits(s));
  s(1, 1) = -2.5;
  EXPECT_FALSE(dyn.admits(s));
  EXPECT_NE(dyn.why_not(s).find("velocity"), std::string::npos);
  s(1, 1) = std::nan("");
  EXPECT_EQ(dyn.why_not(s), "state is not finite");
  EXPECT_THROW(State(1, 3), InvalidArgument);
  EXPECT_THROW(State(2, 4), InvalidArgument);
  EXPECT_THROW((Dynamics{2, 3, Limits{-1, 1, 1}}.validate()), InvalidArgument);
  VecX p(2);
  p << 1, 2;
  const State r = State::at_rest(p, 2);
  EXPECT_EQ(r.dim(), 2);
  EXPECT_EQ(r.order(), 2);
  EXPECT_EQ(r.translated(p).pos()[1], 4.0);
}
