#include "canopy/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace canopy {

void Trajectory::append(const PolySegment& s) {
  if (!segments_.empty() && s.dim() != segments_.front().dim())
    throw InvalidArgument("trajectory segments must share one dimension");
  segments_.push_back(s);
}

double Trajectory::duration() const {
  double T = 0;
  for (const auto& s : segments_) T += s.duration();
  return T;
}

std::pair<size_t, double> Trajectory::locate(double t) const {
  if (segments_.empty()) throw InvalidArgument("empty trajectory has no value");
  if (!(t > 0)) return {0, 0.0};
  double start = 0;
  for (size_t i = 0; i < segments_.size(); ++i) {
    const double T = segments_[i].duration();
    if (t <= start + T || i + 1 == segments_.size()) return {i, std::min(t - start, T)};
    start += T;
  }
  return {segments_.size() - 1, segments_.back().duration()};
}

VecX Trajectory::eval(int k, double t) const {
  const auto [i, tau] = locate(t);
  return segments_[i].eval(k, tau);
}

State Trajectory::state_at(double t, int order) const {
  const auto [i, tau] = locate(t);
  return segments_[i].state_at(tau, order);
}

double Trajectory::max_discontinuity(int order) const {
  double worst = 0;
  for (size_t i = 0; i + 1 < segments_.size(); ++i) {
    const auto& a = segments_[i];
    const auto& b = segments_[i + 1];
    for (int k = 0; k < order; ++k)
      for (int ax = 0; ax < a.dim(); ++ax)
        worst = std::max(worst, std::abs(a.eval(ax, k, a.duration()) - b.eval(ax, k, 0.0)));
  }
  return worst;
}

double Trajectory::max_abs(int k) const {
  double m = 0;
  for (const auto& s : segments_) m = std::max(m, s.max_abs(k));
  return m;
}

PolySegment shift_segment(const PolySegment& s, double shift, double new_duration) {
  // q(s) = sum_k p^{(k)}(shift) / k! s^k  (exact for polynomials)
  PolySegment out(s.dim(), s.num_coeffs(), new_duration);
  for (int ax = 0; ax < s.dim(); ++ax) {
    double fact = 1;
    for (int k = 0; k < s.num_coeffs(); ++k) {
      if (k > 0) fact *= k;
      out.coeff(ax, k) = s.eval(ax, k, shift) / fact;
    }
  }
  return out;
}

double Trajectory::path_length(double step) const {
  if (segments_.empty()) return 0;
  const double T = duration();
  const int n = std::max(2, static_cast<int>(T / step));
  double len = 0;
  VecX prev = eval(0, 0);
  for (int i = 1; i <= n; ++i) {
    const VecX q = eval(0, T * i / n);
    len += (q - prev).norm();
    prev = q;
  }
  return len;
}

double Trajectory::effort(int k) const {
  // 8-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree <= 15.
  static constexpr double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  static constexpr double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  double total = 0;
  for (const auto& seg : segments_) {
    const double h = 0.5 * seg.duration();
    if (!(h > 0)) continue;
    double sum = 0;
    for (int i = 0; i < 4; ++i)
      for (double sgn : {-1.0, 1.0}) sum += w[i] * seg.eval(k, h * (1 + sgn * x[i])).squaredNorm();
    total += h * sum;
  }
  return total;
}

Trajectory Trajectory::slice(double t0, double t1) const {
  Trajectory out;
  if (segments_.empty() || !(t1 > t0)) return out;
  double start = 0;
  for (const auto& s : segments_) {
    const double end = start + s.duration();
    const double a = std::max(t0, start), b = std::min(t1, end);
    if (b > a) out.append(shift_segment(s, a - start, b - a));
    start = end;
    if (start >= t1) break;
  }
  return out;
}

}  // namespace canopy
