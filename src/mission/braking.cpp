#include "canopy/mission/braking.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "canopy/core/error.hpp"
#include "canopy/search/collision.hpp"

namespace canopy {

namespace {

/// One constant-jerk (q = 3) or constant-acceleration (q = 2) phase of one axis.
struct Phase {
  double duration = 0;
  double jerk = 0;
  double acc = 0;  ///< q = 2: the constant acceleration of the phase
};

constexpr double kEps = 1e-12;

void stop_q3(double v0, double a0, double A, double J, std::vector<Phase>& out) {
  double sign = 1;
  if (v0 < 0 || (v0 == 0 && a0 < 0)) {
    sign = -1;
    v0 = -v0;
    a0 = -a0;
  }
  if (v0 <= kEps && std::abs(a0) <= kEps) return;
  a0 = std::clamp(a0, -A, A);
  if (a0 < 0 && v0 < a0 * a0 / (2 * J)) {
    // Decelerating too hard: raise the acceleration to zero first (velocity overshoots to
    // v1 = v0 - a0^2 / (2J) < 0), then stop from (v1, 0).
    out.push_back({-a0 / J, sign * J, 0});
    stop_q3(sign * (v0 - a0 * a0 / (2 * J)), 0.0, A, J, out);
    return;
  }
  // Full profile with a constant-deceleration phase at -A?
  const double hold = (v0 + a0 * a0 / (2 * J) - A * A / J) / A;
  if (hold >= 0) {
    out.push_back({(a0 + A) / J, -sign * J, 0});
    out.push_back({hold, 0, 0});
    out.push_back({A / J, sign * J, 0});
  } else {
    const double ap = std::sqrt(J * v0 + a0 * a0 / 2);
    out.push_back({std::max(0.0, (a0 + ap) / J), -sign * J, 0});
    out.push_back({ap / J, sign * J, 0});
  }
}

void stop_q2(double v0, double A, std::vector<Phase>& out) {
  if (std::abs(v0) <= kEps) return;
  out.push_back({std::abs(v0) / A, 0, v0 > 0 ? -A : A});
}

struct AxisProfile {
  std::vector<Phase> phases;
  std::vector<double> start;          ///< start time of each phase
  std::vector<std::array<double, 3>> state;  ///< (p, v, a) at each phase start
  double end = 0;
};

std::array<double, 3> propagate(const std::array<double, 3>& x, double a, double j, double t) {
  return {x[0] + x[1] * t + a * t * t / 2 + j * t * t * t / 6, x[1] + a * t + j * t * t / 2, a + j * t};
}

}  // namespace

double braking_jerk(const Limits& limits) {
  if (std::isfinite(limits.jmax)) return limits.jmax;
  return 10.0 * limits.amax;
}

Trajectory braking_trajectory(const State& s, const Limits& limits) {
  if (!(limits.amax > 0) || !std::isfinite(limits.amax))
    throw InvalidArgument("braking trajectory: amax must be positive and finite");
  if (!s.is_finite()) throw InvalidArgument("braking trajectory: state is not finite");
  const int d = s.dim(), q = s.order();
  const double A = limits.amax, J = braking_jerk(limits);
  std::vector<AxisProfile> axes(d);
  std::vector<double> breaks{0.0};
  for (int i = 0; i < d; ++i) {
    auto& ax = axes[i];
    if (q == 3) stop_q3(s(1, i), s(2, i), A, J, ax.phases);
    else stop_q2(s(1, i), A, ax.phases);
    std::array<double, 3> x{s(0, i), s(1, i), q == 3 ? std::clamp(s(2, i), -A, A) : 0.0};
    double t = 0;
    for (const auto& ph : ax.phases) {
      const double a = q == 3 ? x[2] : ph.acc;
      ax.start.push_back(t);
      ax.state.push_back({x[0], x[1], a});
      x = propagate({x[0], x[1], a}, a, ph.jerk, ph.duration);
      if (q == 2) x[2] = 0;
      t += ph.duration;
      breaks.push_back(t);
    }
    ax.end = t;
    ax.start.push_back(t);
    ax.state.push_back({x[0], 0.0, 0.0});  // at rest from here on
  }
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> times;
  for (double b : breaks)
    if (times.empty() || b > times.back() + 1e-9) times.push_back(b);
  Trajectory out;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    const double t0 = times[k], T = times[k + 1] - t0;
    PolySegment seg(d, 4, T);
    for (int i = 0; i < d; ++i) {
      const auto& ax = axes[i];
      // Phase containing t0 (the rest phase past the end).
      std::size_t ph = ax.phases.size();
      for (std::size_t m = 0; m < ax.phases.size(); ++m)
        if (t0 < ax.start[m] + ax.phases[m].duration - 1e-9) {
          ph = m;
          break;
        }
      double p, v, a, j;
      if (ph == ax.phases.size()) {
        p = ax.state.back()[0];
        v = a = j = 0;
      } else {
        j = ax.phases[ph].jerk;
        const auto x = propagate(ax.state[ph], ax.state[ph][2], j, t0 - ax.start[ph]);
        p = x[0];
        v = x[1];
        a = q == 3 ? x[2] : ax.phases[ph].acc;
      }
      seg.coeff(i, 0) = p;
      seg.coeff(i, 1) = v;
      seg.coeff(i, 2) = a / 2;
      seg.coeff(i, 3) = j / 6;
    }
    out.append(seg);
  }
  return out;
}

double braking_distance(const State& s, const Limits& limits) {
  const Trajectory t = braking_trajectory(s, limits);
  if (t.empty()) return 0;
  const VecX d = t.eval(0, t.duration()) - s.pos();
  return d.cwiseAbs().maxCoeff();
}

PolySegment hold_segment(const VecX& p, double duration, int num_coeffs) {
  PolySegment seg(static_cast<int>(p.size()), num_coeffs, duration);
  for (int i = 0; i < p.size(); ++i) seg.coeff(i, 0) = p[i];
  return seg;
}

bool trajectory_free(const OccupancyGrid& map, const Trajectory& t, double step, std::uint64_t* checks) {
  if (!(step > 0)) throw InvalidArgument("trajectory_free: step must be positive");
  std::uint64_t n = 0;
  bool ok = true;
  for (const auto& seg : t.segments()) {
    const double T = seg.duration();
    const double speed = speed_bound(seg);
    const auto samples = static_cast<std::uint64_t>(std::ceil(speed * T / step)) + 1;
    for (std::uint64_t k = 0; k <= samples && ok; ++k) {
      const double tau = samples == 0 ? 0 : T * static_cast<double>(k) / static_cast<double>(samples);
      ++n;
      if (map.blocked(seg.eval(0, tau))) ok = false;
    }
    if (!ok) break;
  }
  if (checks) *checks += n;
  return ok;
}

}  // namespace canopy
