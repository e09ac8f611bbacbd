// Independent plan verification. Deliberately shares nothing with collision.cpp or the
// planners: it samples more densely (<= 1/4 cell, from its own speed bound) and tests a disc
// of the robot radius against the raw grid with exact point-to-box distances.
#include "canopy/search/verify.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <vector>

namespace canopy {

namespace {

struct DiscResult {
  bool collides = false;
  double clearance = kInf;  // least distance to a blocked cell within the window
};

DiscResult disc_test(const OccupancyGrid& map, const VecX& q, double r, double window) {
  DiscResult out;
  const int d = map.dim();
  const double res = map.resolution();
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int i = 0; i < d; ++i) {
    lo[i] = static_cast<int>(std::floor((q[i] - window - map.origin()[i]) / res));
    hi[i] = static_cast<int>(std::floor((q[i] + window - map.origin()[i]) / res));
  }
  double best2 = kInf;
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const CellIndex c{x, y, z};
        if (!map.blocked(c)) continue;
        double d2 = 0;
        for (int i = 0; i < d; ++i) {
          const double b0 = map.origin()[i] + c[i] * res, b1 = b0 + res;
          const double e = std::max({b0 - q[i], 0.0, q[i] - b1});
          d2 += e * e;
        }
        best2 = std::min(best2, d2);
      }
  out.clearance = std::sqrt(best2);
  out.collides = best2 < r * r || best2 == 0;
  return out;
}

}  // namespace

std::string VerifyReport::summary() const {
  std::string s = fmt::format("{}: duration {:.3f} s, {} samples, min clearance {:.3f} m, max |v| {:.3f}, max |a| {:.3f}",
                              ok ? "plan holds" : "plan FAILS", duration, samples, min_clearance, max_abs[1],
                              max_abs[2]);
  if (max_abs[3] > 0) s += fmt::format(", max |j| {:.3f}", max_abs[3]);
  s += fmt::format(", max discontinuity {:.2e}", max_discontinuity);
  if (std::isfinite(end_distance)) s += fmt::format(", end {:.3f} m from the goal", end_distance);
  for (const auto& f : findings) s += "\n  - " + f;
  return s;
}

VerifyReport verify_plan(const Trajectory& plan, const OccupancyGrid& map, const VerifyOptions& o) {
  if (!(o.robot_radius >= 0) || !std::isfinite(o.robot_radius))
    throw InvalidArgument(fmt::format("verify: robot radius must be finite and >= 0, got {}", o.robot_radius));
  if (!(o.step_fraction > 0 && o.step_fraction <= 0.25))
    throw InvalidArgument(fmt::format("verify: step_fraction must be in (0, 0.25], got {}", o.step_fraction));
  VerifyReport rep;
  auto fail = [&](std::string f) {
    if (rep.findings.size() < 50) rep.findings.push_back(std::move(f));
  };
  if (plan.empty()) {
    fail("the plan has no segment");
    return rep;
  }
  const int d = map.dim();
  if (plan.dim() != d) {
    fail(fmt::format("the plan is {}D, the map {}D", plan.dim(), d));
    return rep;
  }
  // Finite coefficients, non-negative durations.
  for (std::size_t s = 0; s < plan.size(); ++s) {
    const auto& seg = plan[s];
    bool finite = std::isfinite(seg.duration()) && seg.duration() >= 0;
    for (int i = 0; i < d; ++i)
      for (int k = 0; k < seg.num_coeffs(); ++k) finite = finite && std::isfinite(seg.coeff(i, k));
    if (!finite) {
      fail(fmt::format("segment {} has a negative or non-finite duration or coefficient", s));
      return rep;
    }
  }
  rep.duration = plan.duration();

  // Continuity of derivatives 0..q-1.
  for (std::size_t s = 0; s + 1 < plan.size(); ++s) {
    const auto& a = plan[s];
    const auto& b = plan[s + 1];
    for (int k = 0; k < o.order; ++k)
      for (int i = 0; i < d; ++i) {
        const double jump = std::abs(a.eval(i, k, a.duration()) - b.eval(i, k, 0.0));
        rep.max_discontinuity = std::max(rep.max_discontinuity, jump);
        if (!(jump <= o.continuity_tolerance * std::max(1.0, std::abs(b.eval(i, k, 0.0)))))
          fail(fmt::format("derivative {} on axis {} jumps by {:.3g} between segments {} and {}", k, i, jump, s, s + 1));
      }
  }

  // Limits on derivatives 1..q from exact extrema.
  static const char* names[] = {"position", "velocity", "acceleration", "jerk"};
  for (std::size_t s = 0; s < plan.size(); ++s) {
    const auto& seg = plan[s];
    if (!(seg.duration() > 0)) continue;
    for (int k = 1; k <= std::min(3, o.order); ++k) {
      const double bound = o.limits.of(k);
      for (int i = 0; i < d; ++i) {
        const double m = seg.extrema(i, k).max_abs();
        rep.max_abs[k] = std::max(rep.max_abs[k], m);
        // Written so that a NaN extremum (overflowing coefficients) fails too.
        if (std::isfinite(bound) && !(m <= bound * (1 + o.limit_tolerance) + 1e-9))
          fail(fmt::format("segment {}: {} {:.6g} on axis {} exceeds the limit {:.6g}", s, names[k], m, i, bound));
      }
    }
  }

  // Dense collision test of a disc of the robot radius against the raw grid. The sample count
  // of every segment is computed first, in double: a plan whose count is not finite or whose
  // cell tests (samples x cells of a sample's window) exceed kMaxCellTests (2^26: 14 km of 2D
  // path, 1.2 km of 3D path at 0.1 m cells and radius 0.25 m) is refused instead of being
  // sampled for minutes (or its count converted to an integer from infinity, undefined
  // behaviour). A sample cap alone let a 3D plan of 400 000 samples, 1331 cells each, run
  // past the fuzzer's 10 s (docs/fuzzing.md, finding 12).
  constexpr double kMaxCellTests = 67108864.0;
  const double step = o.step_fraction * map.resolution();
  const double window = o.robot_radius + 2 * map.resolution();
  const double cells_per_sample = std::pow(std::floor(2 * window / map.resolution()) + 2, d);
  const double kMaxSamples = std::floor(kMaxCellTests / cells_per_sample);
  std::vector<std::uint64_t> counts(plan.size(), 1);
  double total = 0;
  for (std::size_t s = 0; s < plan.size(); ++s) {
    const auto& seg = plan[s];
    const double T = seg.duration();
    if (!(T > 0)) {
      total += 1;
      continue;
    }
    double v2 = 0;
    for (int i = 0; i < d; ++i) {
      const double m = seg.extrema(i, 1).max_abs();
      v2 += m * m;
    }
    const double n = std::ceil(std::sqrt(v2) * T / step) + 1;
    total += n;
    if (!(total <= kMaxSamples)) {
      fail(fmt::format("too many samples to verify: {:.3g} by the end of segment {} (at most {:.0f}, {:.0f} cells each; "
                       "that segment: speed bound {:.3g} m/s over {:.3g} s at {:.3g} m spacing)",
                       total, s, kMaxSamples, cells_per_sample, std::sqrt(v2), T, step));
      return rep;
    }
    counts[s] = static_cast<std::uint64_t>(n);
  }
  std::size_t reported = 0;
  VecX q(d);
  for (std::size_t s = 0; s < plan.size(); ++s) {
    const auto& seg = plan[s];
    const double T = seg.duration();
    const std::uint64_t n = counts[s];
    for (std::uint64_t k = 0; k < n; ++k) {
      const double t = n == 1 ? 0.0 : T * static_cast<double>(k) / static_cast<double>(n - 1);
      for (int i = 0; i < d; ++i) q[i] = seg.eval(i, 0, t);
      ++rep.samples;
      const DiscResult r = disc_test(map, q, o.robot_radius, window);
      rep.min_clearance = std::min(rep.min_clearance, r.clearance);
      if (r.collides && reported++ < 5) {
        std::string where;
        for (int i = 0; i < d; ++i) where += fmt::format("{}{:.3f}", i ? ", " : "", q[i]);
        fail(fmt::format("segment {} t = {:.4f} s: the robot at ({}) is {:.3f} m from a blocked cell (radius {})", s, t,
                         where, r.clearance, o.robot_radius));
      }
    }
  }
  if (reported > 5) fail(fmt::format("... {} colliding samples in all", reported));

  // Distances by explicit loops (Eigen's vectorised reductions on VecX trip g++ 12's -Warray-bounds).
  auto dist = [d](const VecX& a, const VecX& b) {
    double s2 = 0;
    for (int i = 0; i < d; ++i) s2 += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(s2);
  };
  const VecX p0 = plan.eval(0, 0.0);
  const VecX p1 = plan.eval(0, rep.duration);
  if (o.start) {
    if (o.start->size() != d) fail("the given start has the wrong dimension");
    else if (dist(p0, *o.start) > 1e-6) fail(fmt::format("the plan begins {:.3g} m from the start", dist(p0, *o.start)));
  }
  if (o.goal) {
    if (o.goal->size() != d) {
      fail("the given goal has the wrong dimension");
    } else {
      rep.end_distance = dist(p1, *o.goal);
      if (!(rep.end_distance <= o.goal_tolerance + 1e-9))
        fail(fmt::format("the plan ends {:.3f} m from the goal (tolerance {})", rep.end_distance, o.goal_tolerance));
    }
  }
  rep.ok = rep.findings.empty();
  return rep;
}

}  // namespace canopy
