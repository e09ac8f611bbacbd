#pragma once
// Internals of the BVP solver (not installed): the per-axis polynomials of the fixed-duration
// optimum as functions of normalised time s = t / T and of T, and the candidate durations.
#include <array>
#include <cstdint>

#include "canopy/core/polynomial.hpp"
#include "canopy/core/state.hpp"

namespace canopy::bvp_detail {

inline constexpr int kCoef = 6;            ///< coefficients of position in s (quintic)
inline constexpr int kMaxCandidates = 256;
inline constexpr double kLimitTol = 1e-9;  ///< relative slack on every limit (rounding)

/// One axis: T^k x^(k)(s T) = A_k(s) + T B_k(s) + T^2 C_k(s) for k = 0..q (k = 0: minus p0
/// in A... position; A from the displacement D, B from the velocities, C from the accelerations).
struct AxisPoly {
  int q = 3;
  double D = 0;
  double A[4][kCoef], B[4][kCoef], C[4][kCoef];
  int size[4];                 ///< coefficients in s of derivative k
  std::array<double, 6> k{};   ///< effort J(T) = sum_i k[i] / T^i
  void build(int order, double p0, double p1, double v0, double v1, double a0, double a1);
};

struct Problem {
  int dim = 2, q = 3;
  bool identical = false;
  std::array<AxisPoly, kMaxDim> axis;
  std::array<double, 6> K{};  ///< effort coefficients summed over axes

  /// False when the states do not fit the dynamics (d, q, finite, inside the limits).
  bool setup(const Dynamics& dyn, const State& from, const State& to);
  double cost(double rho, double T) const;
  /// Exact: every derivative 1..q within its (finite) limit on all of [0, T].
  bool feasible(const Limits& lim, double T) const;
  /// Candidate interval ends in (0, Tmax], unordered, possibly with spurious ones.
  int candidates(const Limits& lim, double Tmax, double* out) const;
  /// The same for one constraint |x_ax^(k)| <= L_k (at most 62 candidates; needs capacity >= 64).
  int candidates(const Limits& lim, double Tmax, int ax, int k, double* out, int capacity) const;
  /// Constraints (bits constraint_bit(ax, k)) among `mask` violated at T (all, or the first).
  std::uint32_t violations(const Limits& lim, double T, std::uint32_t mask, bool first_only) const;
  static constexpr std::uint32_t constraint_bit(int ax, int k) { return 1u << (4 * ax + k); }
  /// Stationary points of the cost in (0, Tmax].
  int stationary(double rho, double Tmax, double* out) const;
};

}  // namespace canopy::bvp_detail
