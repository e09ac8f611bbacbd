#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <fmt/format.h>

#include "canopy/bvp/bvp.hpp"
#include "canopy/core/trajectory.hpp"

using namespace canopy;

namespace {

// Under AddressSanitizer (CI's sanitizer build) the seeded property tests run on a fifth of
// the cases; the Release build runs all of them (>= 10^4 each).
#if defined(__SANITIZE_ADDRESS__)
constexpr int kReduce = 5;
#else
constexpr int kReduce = 1;
#endif

Dynamics make_dyn(int dim, int order, double vmax = kInf, double amax = kInf, double jmax = kInf) {
  Dynamics d;
  d.dim = dim;
  d.order = order;
  d.limits = Limits{vmax, amax, jmax};
  return d;
}

/// A random state with position in [-box, box]^d and |v| <= vscale, |a| <= ascale per axis.
State random_state(std::mt19937_64& rng, int dim, int order, double box, double vscale, double ascale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s(dim, order);
  for (int i = 0; i < dim; ++i) {
    s(0, i) = box * u(rng);
    s(1, i) = vscale * u(rng);
    if (order == 3) s(2, i) = ascale * u(rng);
  }
  return s;
}

/// Composite Gauss-Legendre (5 points, `pieces` panels) of |derivative k|^2 over [0, T].
double quadrature_effort(const PolySegment& seg, int k, int pieces = 40) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                              0.2369268850561891};
  const double T = seg.duration(), h = T / pieces;
  double sum = 0;
  for (int p = 0; p < pieces; ++p)
    for (int j = 0; j < 5; ++j) {
      const double t = h * p + 0.5 * h * (1 + x[j]);
      sum += 0.5 * h * w[j] * seg.eval(k, t).squaredNorm();
    }
  return sum;
}

/// Largest |derivative k| / limit - 1 over a dense sample of [0, T] (independent of the
/// solver's exact extrema).
double sampled_violation(const PolySegment& seg, const Limits& lim, int order, int samples = 400) {
  double worst = -kInf;
  for (int k = 1; k <= order; ++k) {
    const double L = lim.of(k);
    if (!std::isfinite(L)) continue;
    for (int i = 0; i <= samples; ++i) {
      const double t = seg.duration() * i / samples;
      for (int ax = 0; ax < seg.dim(); ++ax) worst = std::max(worst, std::abs(seg.eval(ax, k, t)) / L - 1);
    }
  }
  return worst;
}

/// Every component at full precision, to reproduce a failure.
std::string exact(const State& s) {
  std::string out;
  for (int k = 0; k < s.order(); ++k)
    for (int i = 0; i < s.dim(); ++i) out += fmt::format("{}{:.17g}", out.empty() ? "" : " ", s(k, i));
  return out;
}

}  // namespace

TEST(Bvp, StatusNames) {
  EXPECT_STREQ(to_string(BvpStatus::ok), "ok");
  EXPECT_STREQ(to_string(BvpStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(BvpStatus::invalid), "invalid");
}

TEST(Bvp, RestToRestKnownEffortQuintic) {
  const BvpSolver solver(make_dyn(3, 3), BvpOptions{10.0, 20.0});
  for (double D : {0.5, 1.0, 3.0}) {
    for (double T : {0.5, 1.0, 2.5}) {
      VecX p0(3), p1(3);
      p0 << 1, 2, 3;
      p1 << 1 + D, 2, 3 - 2 * D;  // two axes move: D and -2D
      const State a = State::at_rest(p0, 3), b = State::at_rest(p1, 3);
      const double expected = 720 * (D * D + 4 * D * D) / std::pow(T, 5);
      EXPECT_NEAR(solver.effort(a, b, T), expected, 1e-9 * expected);
    }
  }
  // Unconstrained optimum: rho T^6 = 5 * 720 D^2.
  VecX p1(3);
  p1 << 2, 0, 0;
  const State a = State::at_rest(VecX::Zero(3), 3), b = State::at_rest(p1, 3);
  const BvpResult r = solver.solve_unconstrained(a, b);
  ASSERT_TRUE(r.ok());
  const double Tstar = std::pow(5 * 720 * 4 / 10.0, 1.0 / 6.0);
  EXPECT_NEAR(r.duration, Tstar, 1e-12 * Tstar);
  EXPECT_NEAR(r.effort, 720 * 4 / std::pow(Tstar, 5), 1e-9);
  EXPECT_NEAR(r.cost, 10 * Tstar + 720 * 4 / std::pow(Tstar, 5), 1e-9);
  // The rest-to-rest quintic is D (10 s^3 - 15 s^4 + 6 s^5): peak velocity 1.875 D / T.
  const PolySegment seg = solver.segment(a, b, 2.0);
  EXPECT_NEAR(seg.extrema(0, 1).max, 1.875 * 2 / 2.0, 1e-12);
}

TEST(Bvp, RestToRestKnownEffortCubic) {
  const BvpSolver solver(make_dyn(2, 2), BvpOptions{4.0, 20.0});
  VecX p1(2);
  p1 << 3, -1;
  const State a = State::at_rest(VecX::Zero(2), 2), b = State::at_rest(p1, 2);
  for (double T : {0.3, 1.0, 4.0}) EXPECT_NEAR(solver.effort(a, b, T), 12 * 10 / std::pow(T, 3), 1e-9);
  // rho T^4 = 3 * 12 D^2.
  const BvpResult r = solver.solve_unconstrained(a, b);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.duration, std::pow(3 * 12 * 10 / 4.0, 0.25), 1e-12);
  const BvpResult c = solver.solve(a, b);  // no limits: same answer
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c.cost, r.cost, 1e-12 * r.cost);
}

TEST(Bvp, IdenticalStatesCostNothing) {
  const BvpSolver solver(make_dyn(2, 3, 5, 3), BvpOptions{});
  std::mt19937_64 rng(1);
  for (int i = 0; i < 20; ++i) {
    const State s = random_state(rng, 2, 3, 2, 4, 2);
    PolySegment seg;
    const BvpResult r = solver.solve(s, s, seg);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.duration, 0.0);
    EXPECT_EQ(r.cost, 0.0);
    EXPECT_EQ(r.effort, 0.0);
    EXPECT_EQ(seg.duration(), 0.0);
    EXPECT_LE(seg.state_at(0, 3).max_abs_diff(s), 1e-15);
    EXPECT_EQ(solver.lower_bound(s, s), 0.0);
  }
}

TEST(Bvp, BoundaryConditionsAndEffortQuadrature) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> uT(0.2, 6.0);
  for (int order : {2, 3})
    for (int dim : {2, 3}) {
      const BvpSolver solver(make_dyn(dim, order), BvpOptions{});
      for (int i = 0; i < 2500 / kReduce; ++i) {
        const State a = random_state(rng, dim, order, 4, 5, 3), b = random_state(rng, dim, order, 4, 5, 3);
        const double T = uT(rng);
        const PolySegment seg = solver.segment(a, b, T);
        ASSERT_EQ(seg.duration(), T);
        EXPECT_LE(seg.state_at(0, order).max_abs_diff(a), 1e-9);
        EXPECT_LE(seg.state_at(T, order).max_abs_diff(b), 1e-9) << T;
        const double J = solver.effort(a, b, T);
        const double Jq = quadrature_effort(seg, order);
        EXPECT_NEAR(J, Jq, 1e-8 * std::max(1.0, Jq));
        // Trajectory::effort (the mission's plan cost) is the same integral, split anywhere.
        const Trajectory whole({seg});
        const double cut = 0.3 * T;
        Trajectory split = whole.slice(0, cut);
        const Trajectory rest = whole.slice(cut, T);
        for (const auto& piece : rest.segments()) split.append(piece);
        ASSERT_EQ(split.size(), 2u);
        EXPECT_NEAR(whole.effort(order), J, 1e-8 * std::max(1.0, J));
        EXPECT_NEAR(split.effort(order), J, 1e-8 * std::max(1.0, J));
      }
    }
}

TEST(Bvp, FixedDurationOptimumBeatsAdmissiblePerturbations) {
  // Adding t^q (T - t)^q r(t) keeps all boundary derivatives 0..q-1: an admissible perturbation.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uT(0.3, 4.0), ue(-1, 1);
  for (int order : {2, 3}) {
    const BvpSolver solver(make_dyn(3, order), BvpOptions{});
    for (int i = 0; i < 10000 / kReduce; ++i) {
      const State a = random_state(rng, 3, order, 4, 5, 3), b = random_state(rng, 3, order, 4, 5, 3);
      const double T = uT(rng);
      const PolySegment seg = solver.segment(a, b, T);
      const double J = quadrature_effort(seg, order, 8);
      PolySegment pert(3, 8, T);
      for (int ax = 0; ax < 3; ++ax)
        for (int m = 0; m < seg.num_coeffs(); ++m) pert.coeff(ax, m) = seg.coeff(ax, m);
      // bump(t) = eps * t^q (T - t)^q, scaled to be O(1) in size.
      const double eps = ue(rng) * std::pow(2.0 / T, 2 * order);
      const int ax = i % 3;
      // t^q (T - t)^q expanded: sum_j C(q, j) (-1)^j T^(q-j) t^(q+j).
      for (int j = 0; j <= order; ++j) {
        const double binom = order == 3 ? (j == 0 || j == 3 ? 1 : 3) : (j == 1 ? 2 : 1);
        pert.coeff(ax, order + j) += eps * binom * ((j % 2) ? -1 : 1) * std::pow(T, order - j);
      }
      ASSERT_LE(pert.state_at(T, order).max_abs_diff(b), 1e-8);
      const double Jp = quadrature_effort(pert, order, 8);
      EXPECT_GE(Jp, J - 1e-9 * std::max(1.0, J));
    }
  }
}

TEST(Bvp, UnconstrainedOptimumIsStationaryAndBeatsDenseGrid) {
  std::mt19937_64 rng(4);
  for (int order : {2, 3}) {
    const BvpSolver solver(make_dyn(2, order), BvpOptions{10.0, 20.0});
    for (int i = 0; i < 10000 / kReduce; ++i) {
      const State a = random_state(rng, 2, order, 4, 5, 3), b = random_state(rng, 2, order, 4, 5, 3);
      const BvpResult r = solver.solve_unconstrained(a, b);
      ASSERT_TRUE(r.ok());
      const double T = r.duration;
      ASSERT_GT(T, 0);
      auto C = [&](double t) { return 10.0 * t + solver.effort(a, b, t); };
      EXPECT_NEAR(r.cost, C(T), 1e-12 * r.cost);
      // Stationary: central difference of C vanishes relative to its scale.
      const double h = 1e-5 * T;
      const double dC = (C(T + h) - C(T - h)) / (2 * h);
      EXPECT_NEAR(dC, 0.0, 1e-5 * (10.0 + r.effort / T)) << a.to_string() << " -> " << b.to_string();
      if (i % 10 == 0)  // dense grid on a tenth of the cases (the grid is the expensive part)
        for (int g = 1; g <= 2000; ++g) {
          EXPECT_GE(C(g * 0.005), r.cost * (1 - 1e-12));
        }
    }
  }
}

namespace {

struct ConstrainedStats {
  int solved = 0, infeasible = 0;
  double lb_ratio_sum = 0;  // sum of lower_bound / cost over solved pairs
};

/// The limits property test: returned primitives keep the limits (dense sampling), no grid
/// duration is feasible and cheaper, infeasible pairs have no feasible grid duration, and the
/// lower bound never exceeds the cost.
ConstrainedStats check_constrained(const Dynamics& dyn, double rho, double Tmax, int cases, std::uint64_t seed,
                                   double vscale, double ascale, int grid) {
  const BvpSolver solver(dyn, BvpOptions{rho, Tmax});
  std::mt19937_64 rng(seed);
  ConstrainedStats st;
  cases /= kReduce;
  for (int i = 0; i < cases; ++i) {
    const State a = random_state(rng, dyn.dim, dyn.order, 2, vscale, ascale);
    const State b = random_state(rng, dyn.dim, dyn.order, 2, vscale, ascale);
    PolySegment seg;
    const BvpResult r = solver.solve(a, b, seg);
    EXPECT_NE(r.status, BvpStatus::invalid);
    const double lb = solver.lower_bound(a, b);
    if (r.ok()) {
      ++st.solved;
      EXPECT_TRUE(std::isfinite(r.cost));
      EXPECT_GT(r.duration, 0);
      EXPECT_LE(r.duration, Tmax);
      EXPECT_NEAR(r.cost, rho * r.duration + r.effort, 1e-12 * r.cost);
      EXPECT_LE(seg.state_at(r.duration, dyn.order).max_abs_diff(b), 1e-9);
      EXPECT_LE(sampled_violation(seg, dyn.limits, dyn.order), 1e-6) << a.to_string() << " -> " << b.to_string();
      EXPECT_LE(lb, r.cost * (1 + 1e-12));
      st.lb_ratio_sum += lb / r.cost;
    } else {
      ++st.infeasible;
    }
    // Grid over (0, Tmax]: nothing feasible is cheaper (or feasible at all when infeasible);
    // every tenth case on a ten times finer grid.
    const int points = i % 10 == 0 ? 10 * grid : grid;
    for (int g = 1; g <= points; ++g) {
      const double T = Tmax * g / points;
      if (!solver.feasible(a, b, T)) continue;
      const double c = rho * T + solver.effort(a, b, T);
      if (!r.ok()) {
        ADD_FAILURE() << "reported infeasible, but T=" << T << " is feasible: " << a.to_string() << " -> "
                      << b.to_string();
        break;
      }
      if (c < r.cost * (1 - 1e-9)) {
        ADD_FAILURE() << "grid T=" << T << " cost " << c << " beats T=" << r.duration << " cost " << r.cost
                      << ": " << exact(a) << "  " << exact(b);
        break;
      }
    }
  }
  return st;
}

}  // namespace

TEST(Bvp, ConstrainedQuinticRealisticStates2D) {
  // Realistic: vmax 5, amax 3, jmax inf, rho 10, positions in a 4 m box.
  const auto st = check_constrained(make_dyn(2, 3, 5, 3), 10, 10, 10000, 11, 5, 3, 300);
  std::printf("[bvp] q=3 2D realistic: %d solved, %d infeasible (%.1f%%), mean lower_bound/cost %.3f\n", st.solved,
              st.infeasible, 100.0 * st.infeasible / (st.solved + st.infeasible), st.lb_ratio_sum / st.solved);
  EXPECT_GT(st.solved, 1000 / kReduce);
}

TEST(Bvp, ConstrainedQuinticRealisticStates3D) {
  const auto st = check_constrained(make_dyn(3, 3, 5, 3), 10, 10, 10000, 12, 5, 3, 300);
  std::printf("[bvp] q=3 3D realistic: %d solved, %d infeasible (%.1f%%), mean lower_bound/cost %.3f\n", st.solved,
              st.infeasible, 100.0 * st.infeasible / (st.solved + st.infeasible), st.lb_ratio_sum / st.solved);
  EXPECT_GT(st.solved, 1000 / kReduce);
}

TEST(Bvp, ConstrainedQuinticWithJerkLimit) {
  const auto st = check_constrained(make_dyn(2, 3, 3, 2, 4), 5, 10, 10000, 13, 3, 2, 300);
  std::printf("[bvp] q=3 2D jmax=4: %d solved, %d infeasible\n", st.solved, st.infeasible);
  EXPECT_GT(st.solved, 1000 / kReduce);
}

TEST(Bvp, ConstrainedCubic) {
  const auto st = check_constrained(make_dyn(3, 2, 3, 2), 10, 10, 10000, 14, 3, 2, 300);
  std::printf("[bvp] q=2 3D vmax=3 amax=2: %d solved, %d infeasible\n", st.solved, st.infeasible);
  EXPECT_GT(st.solved, 1000 / kReduce);
}

TEST(Bvp, FeasibleMatchesDenseSampling) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uT(0.05, 8.0);
  const Dynamics dyn = make_dyn(3, 3, 5, 3, 10);
  const BvpSolver solver(dyn, BvpOptions{});
  int agree = 0;
  for (int i = 0; i < 10000 / kReduce; ++i) {
    const State a = random_state(rng, 3, 3, 2, 5, 3), b = random_state(rng, 3, 3, 2, 5, 3);
    const double T = uT(rng);
    const double v = sampled_violation(solver.segment(a, b, T), dyn.limits, 3, 300);
    const bool f = solver.feasible(a, b, T);
    if (f) {
      EXPECT_LE(v, 1e-9) << T;  // exact says feasible: no sample violates
    }
    if (v > 1e-6) {
      EXPECT_FALSE(f) << T;  // a sample violates: exact says infeasible
    }
    agree += (f == (v <= 0));
  }
  EXPECT_GT(agree, 9900 / kReduce);
}

TEST(Bvp, MovingAwayAtTheLimitIsInfeasible) {
  const BvpSolver solver(make_dyn(2, 3, 5, 3), BvpOptions{});
  VecX p(2), v(2), a(2);
  p << 0, 0;
  v << 5, 0;
  a << 1, 0;  // at vmax and still accelerating outwards
  const State from = State::from(p, v, a);
  const State to = State::at_rest(VecX::Zero(2), 3);
  EXPECT_EQ(solver.solve(from, to).status, BvpStatus::infeasible);
  EXPECT_EQ(solver.solve(to, State::from(p, v, -a)).status, BvpStatus::infeasible);  // arriving from beyond
}

TEST(Bvp, LimitsBindKnownCase) {
  // Rest to rest over D: peak velocity 1.875 D / T, so with vmax binding T = 1.875 D / vmax
  // (when the unconstrained optimum is shorter and acceleration does not bind).
  const double D = 4, vmax = 2;
  const BvpSolver solver(make_dyn(2, 3, vmax, 100), BvpOptions{1000.0, 20.0});
  VecX p1(2);
  p1 << D, 0;
  const State a = State::at_rest(VecX::Zero(2), 3), b = State::at_rest(p1, 3);
  const BvpResult u = solver.solve_unconstrained(a, b);
  ASSERT_LT(u.duration, 1.875 * D / vmax);
  const BvpResult r = solver.solve(a, b);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.duration, 1.875 * D / vmax, 1e-9);
  EXPECT_GT(r.cost, u.cost);
}

TEST(Bvp, MaxDurationBoundsTheSearch) {
  // A tiny rho wants a very long primitive; it is cut at max_duration.
  const BvpSolver solver(make_dyn(2, 3), BvpOptions{1e-3, 5.0});
  VecX p1(2);
  p1 << 1, 1;
  const BvpResult r = solver.solve(State::at_rest(VecX::Zero(2), 3), State::at_rest(p1, 3));
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.duration, 5.0);
}

TEST(Bvp, BadInputIsInvalid) {
  const Dynamics dyn = make_dyn(2, 3, 5, 3);
  EXPECT_THROW(BvpSolver(dyn, BvpOptions{0.0, 10}), InvalidArgument);
  EXPECT_THROW(BvpSolver(dyn, BvpOptions{-1.0, 10}), InvalidArgument);
  EXPECT_THROW(BvpSolver(dyn, BvpOptions{std::nan(""), 10}), InvalidArgument);
  EXPECT_THROW(BvpSolver(dyn, BvpOptions{10, 0}), InvalidArgument);
  EXPECT_THROW(BvpSolver(dyn, BvpOptions{10, kInf}), InvalidArgument);
  EXPECT_THROW(BvpSolver(make_dyn(2, 3, -1, 3), BvpOptions{}), InvalidArgument);
  EXPECT_THROW(BvpSolver(make_dyn(2, 3, std::nan(""), 3), BvpOptions{}), InvalidArgument);
  EXPECT_THROW(BvpSolver(make_dyn(4, 3), BvpOptions{}), InvalidArgument);

  const BvpSolver solver(dyn, BvpOptions{});
  const State ok = State::at_rest(VecX::Zero(2), 3);
  State nan_state = ok;
  nan_state(0, 1) = std::nan("");
  State fast = ok;
  fast(1, 0) = 5.5;  // beyond vmax
  State hard = ok;
  hard(2, 1) = -3.5;  // beyond amax
  const State wrong_dim(3, 3), wrong_order(2, 2);
  for (const State& bad : {nan_state, fast, hard, wrong_dim, wrong_order}) {
    for (const auto& r : {solver.solve(ok, bad), solver.solve(bad, ok), solver.solve_unconstrained(bad, ok)}) {
      EXPECT_EQ(r.status, BvpStatus::invalid);
      EXPECT_FALSE(r.ok());
      EXPECT_EQ(r.cost, kInf);  // never NaN dressed as a cost
      EXPECT_EQ(r.duration, kInf);
    }
    EXPECT_FALSE(solver.feasible(ok, bad, 1.0));
    EXPECT_FALSE(std::isnan(solver.lower_bound(ok, bad)));
  }
  EXPECT_THROW(solver.effort(ok, wrong_dim, 1.0), InvalidArgument);
  EXPECT_THROW(solver.effort(ok, nan_state, 1.0), InvalidArgument);
  EXPECT_THROW(solver.segment(ok, ok.translated(VecX::Ones(2)), -1.0), InvalidArgument);
  EXPECT_THROW(solver.segment(ok, ok.translated(VecX::Ones(2)), std::nan("")), InvalidArgument);
  EXPECT_FALSE(solver.feasible(ok, ok.translated(VecX::Ones(2)), 0.0));
  EXPECT_FALSE(solver.feasible(ok, ok.translated(VecX::Ones(2)), std::nan("")));
}

TEST(Bvp, FeasibilityIsNotMonotoneInDuration) {
  // Find (seeded) pairs whose feasible durations form at least two separate intervals (two
  // feasible runs on a fine grid of T, with an infeasible T between them), and check that the
  // solver returns a feasible duration no dearer than every feasible grid duration — so it
  // does not stop at the first feasible interval.
  const Dynamics dyn = make_dyn(2, 3, 5, 3);
  const BvpSolver solver(dyn, BvpOptions{10, 10});
  std::mt19937_64 rng(21);
  int found = 0;
  for (int i = 0; i < 3000 && found < 5; ++i) {
    const State a = random_state(rng, 2, 3, 2, 5, 3), b = random_state(rng, 2, 3, 2, 5, 3);
    int runs = 0;
    bool prev = false;
    for (int g = 1; g <= 400; ++g) {
      const bool f = solver.feasible(a, b, 10.0 * g / 400);
      if (f && !prev) ++runs;
      prev = f;
    }
    if (runs < 2) continue;
    double grid_best = kInf;
    for (int g = 1; g <= 4000; ++g) {
      const double T = 10.0 * g / 4000;
      if (solver.feasible(a, b, T)) grid_best = std::min(grid_best, 10.0 * T + solver.effort(a, b, T));
    }
    ++found;
    SCOPED_TRACE(a.to_string() + " -> " + b.to_string());
    const BvpResult r = solver.solve(a, b);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(solver.feasible(a, b, r.duration * (1 + 1e-9)) || solver.feasible(a, b, r.duration));
    EXPECT_LE(r.cost, grid_best * (1 + 1e-9) + 1e-9);
    EXPECT_NEAR(r.cost, 10.0 * r.duration + solver.effort(a, b, r.duration), 1e-6 * r.cost);
  }
  EXPECT_GE(found, 1) << "no pair with a feasible set of two or more intervals in 3000 seeded pairs";
}
