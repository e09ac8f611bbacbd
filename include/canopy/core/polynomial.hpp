#pragma once
/// @file Univariate polynomials (ascending coefficients), their real roots in an interval,
/// and the polynomial segment: one polynomial per axis over a local time [0, T].
#include <Eigen/Core>
#include <span>

#include "canopy/core/state.hpp"

namespace canopy {

/// p(t) = sum_k c[k] t^k (Horner).
double poly_eval(std::span<const double> c, double t);
/// m-th derivative of p at t.
double poly_eval_derivative(std::span<const double> c, int m, double t);

/// All real roots of p in [lo, hi], ascending, written to `out` (capacity >= degree);
/// returns how many. Roots are isolated recursively between the roots of p' (where p is
/// monotone), then refined by safeguarded Newton-bisection to full double precision.
/// A root of even multiplicity is reported once. An identically zero p has no roots.
/// Supports up to 16 coefficients; throws InvalidArgument beyond.
int real_roots(std::span<const double> c, double lo, double hi, double* out);

/// Minimum and maximum of a scalar function over an interval, and where they occur.
struct Extremum {
  double min = 0, max = 0;
  double t_min = 0, t_max = 0;
  double max_abs() const { return std::max(-min, max); }
};

/// Exact extrema of p over [lo, hi] (endpoints and the real roots of p').
Extremum poly_extrema(std::span<const double> c, double lo, double hi);

inline constexpr int kMaxCoeffs = 8;  ///< up to degree 7 per axis

/// One polynomial per axis in local time t in [0, duration]:
/// x_i(t) = sum_k coeffs(i, k) t^k.
class PolySegment {
 public:
  using Coeffs = Eigen::Matrix<double, kMaxDim, kMaxCoeffs>;

  PolySegment() : PolySegment(2, 1, 0.0) {}
  /// Zero polynomial in d = 2 or 3 with `num_coeffs` (1..8) coefficients per axis; throws InvalidArgument.
  PolySegment(int dim, int num_coeffs, double duration);

  int dim() const { return dim_; }
  int num_coeffs() const { return ncoef_; }
  double duration() const { return duration_; }
  void set_duration(double T) { duration_ = T; }

  double& coeff(int axis, int power) { return c_(axis, power); }
  double coeff(int axis, int power) const { return c_(axis, power); }
  /// Coefficients of one axis, ascending powers (copied out: storage is column-major).
  Eigen::Matrix<double, kMaxCoeffs, 1> coeff_row(int axis) const { return c_.row(axis).transpose(); }

  /// Derivative `k` of axis `axis` at local time t (t is not clamped).
  double eval(int axis, int k, double t) const;
  /// Derivative `k` on all axes at t.
  VecX eval(int k, double t) const;
  /// The state (derivatives 0..order-1) at t.
  State state_at(double t, int order) const;

  /// Exact extrema of derivative k of one axis over [0, duration].
  Extremum extrema(int axis, int k) const;
  /// max over axes of |derivative k| on [0, duration].
  double max_abs(int k) const;

  /// The same segment moved by `offset` in space.
  PolySegment translated(const VecX& offset) const;

 private:
  int dim_;
  int ncoef_;
  double duration_;
  Coeffs c_;
};

}  // namespace canopy
