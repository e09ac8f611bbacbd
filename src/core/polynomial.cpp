#include "canopy/core/polynomial.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>

namespace canopy {

namespace {
constexpr int kMaxRootCoeffs = 16;

/// Degree after dropping (relatively) zero leading coefficients.
int effective_size(std::span<const double> c) {
  int n = static_cast<int>(c.size());
  double scale = 0;
  for (double x : c) scale = std::max(scale, std::abs(x));
  if (scale == 0) return 0;
  while (n > 0 && std::abs(c[n - 1]) <= 1e-14 * scale) --n;
  return n;
}

/// The single root of p on [a, b] where p(a), p(b) have opposite signs (or one is zero).
double refine_root(std::span<const double> c, double a, double b, double fa) {
  double lo = a, hi = b;
  const bool rising = fa < 0;
  double t = 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    const double f = poly_eval(c, t);
    if (f == 0) return t;
    if ((f < 0) == rising) lo = t; else hi = t;
    const double df = poly_eval_derivative(c, 1, t);
    double next = (df != 0) ? t - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)) ||
        hi - lo <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)))
      return next;
    t = next;
  }
  return t;
}
}  // namespace

double poly_eval(std::span<const double> c, double t) {
  double r = 0;
  for (size_t k = c.size(); k-- > 0;) r = r * t + c[k];
  return r;
}

double poly_eval_derivative(std::span<const double> c, int m, double t) {
  double r = 0;
  const int n = static_cast<int>(c.size());
  for (int k = n - 1; k >= m; --k) {
    double f = 1;
    for (int j = 0; j < m; ++j) f *= static_cast<double>(k - j);
    r = r * t + f * c[k];
  }
  return r;
}

int real_roots(std::span<const double> c, double lo, double hi, double* out) {
  if (c.size() > static_cast<size_t>(kMaxRootCoeffs))
    throw InvalidArgument(fmt::format("real_roots supports at most {} coefficients, got {}", kMaxRootCoeffs, c.size()));
  const int n = effective_size(c);
  if (n <= 1 || !(lo <= hi)) return 0;  // constant (zero or not): no isolated roots
  if (n == 2) {
    const double r = -c[0] / c[1];
    if (r >= lo && r <= hi) { out[0] = r; return 1; }
    return 0;
  }
  // Critical points: roots of the derivative split [lo, hi] into monotone pieces.
  std::array<double, kMaxRootCoeffs> dc{};
  for (int k = 1; k < n; ++k) dc[k - 1] = k * c[k];
  std::array<double, kMaxRootCoeffs + 1> pts{};
  int np = 0;
  pts[np++] = lo;
  np += real_roots(std::span<const double>(dc.data(), n - 1), lo, hi, pts.data() + np);
  pts[np++] = hi;
  int count = 0;
  double fa = poly_eval(c, pts[0]);
  for (int i = 0; i + 1 < np; ++i) {
    const double a = pts[i], b = pts[i + 1];
    const double fb = poly_eval(c, b);
    double root = std::numeric_limits<double>::quiet_NaN();
    if (fa == 0) root = a;
    else if (fb == 0 && i + 2 == np) root = b;
    else if ((fa < 0) != (fb < 0) && fb != 0) root = refine_root(c, a, b, fa);
    if (!std::isnan(root) && (count == 0 || root > out[count - 1])) out[count++] = root;
    fa = fb;
  }
  // A double root at a critical point: |p| tiny there relative to the coefficients.
  // (Sign changes miss it; accept critical points where p vanishes to rounding.)
  double scale = 0;
  for (int k = 0; k < n; ++k) scale = std::max(scale, std::abs(c[k]) * std::pow(std::max(1.0, std::max(std::abs(lo), std::abs(hi))), k));
  for (int i = 1; i + 1 < np; ++i) {
    const double t = pts[i];
    if (std::abs(poly_eval(c, t)) <= 1e-13 * scale) {
      bool present = false;
      for (int j = 0; j < count; ++j)
        if (std::abs(out[j] - t) <= 1e-9 * std::max(1.0, std::abs(t))) present = true;
      if (!present) {
        out[count++] = t;
        std::sort(out, out + count);
      }
    }
  }
  return count;
}

Extremum poly_extrema(std::span<const double> c, double lo, double hi) {
  Extremum e;
  auto consider = [&](double t, bool first) {
    const double v = poly_eval(c, t);
    if (first || v < e.min) { e.min = v; e.t_min = t; }
    if (first || v > e.max) { e.max = v; e.t_max = t; }
  };
  consider(lo, true);
  consider(hi, false);
  const int n = effective_size(c);
  if (n >= 3) {
    std::array<double, kMaxRootCoeffs> dc{};
    for (int k = 1; k < n; ++k) dc[k - 1] = k * c[k];
    std::array<double, kMaxRootCoeffs> roots{};
    const int nr = real_roots(std::span<const double>(dc.data(), n - 1), lo, hi, roots.data());
    for (int i = 0; i < nr; ++i) consider(roots[i], false);
  }
  return e;
}

PolySegment::PolySegment(int dim, int num_coeffs, double duration)
    : dim_(dim), ncoef_(num_coeffs), duration_(duration), c_(Coeffs::Zero()) {
  if (dim < 2 || dim > kMaxDim) throw InvalidArgument(fmt::format("segment dimension must be 2 or 3, got {}", dim));
  if (num_coeffs < 1 || num_coeffs > kMaxCoeffs)
    throw InvalidArgument(fmt::format("segment needs 1..{} coefficients per axis, got {}", kMaxCoeffs, num_coeffs));
}

double PolySegment::eval(int axis, int k, double t) const {
  const auto row = coeff_row(axis);
  return poly_eval_derivative(std::span<const double>(row.data(), ncoef_), k, t);
}

VecX PolySegment::eval(int k, double t) const {
  VecX v(dim_);
  for (int i = 0; i < dim_; ++i) v[i] = eval(i, k, t);
  return v;
}

State PolySegment::state_at(double t, int order) const {
  State s(dim_, order);
  for (int k = 0; k < order; ++k)
    for (int i = 0; i < dim_; ++i) s(k, i) = eval(i, k, t);
  return s;
}

Extremum PolySegment::extrema(int axis, int k) const {
  const auto row = coeff_row(axis);
  std::array<double, kMaxCoeffs> d{};
  const int n = ncoef_ - k;
  if (n <= 0) return Extremum{};
  for (int p = k; p < ncoef_; ++p) {
    double f = 1;
    for (int j = 0; j < k; ++j) f *= static_cast<double>(p - j);
    d[p - k] = f * row[p];
  }
  return poly_extrema(std::span<const double>(d.data(), n), 0.0, duration_);
}

double PolySegment::max_abs(int k) const {
  double m = 0;
  for (int i = 0; i < dim_; ++i) m = std::max(m, extrema(i, k).max_abs());
  return m;
}

PolySegment PolySegment::translated(const VecX& offset) const {
  if (offset.size() != dim_) throw InvalidArgument("segment translation has the wrong dimension");
  PolySegment s = *this;
  for (int i = 0; i < dim_; ++i) s.c_(i, 0) += offset[i];
  return s;
}

}  // namespace canopy
