#pragma once
/// @file States of a chain of integrators and their limits.
///
/// Dimension d (2 or 3) and order q (2: (p, v) with acceleration input; 3: (p, v, a) with
/// jerk input) are *runtime* values with a fixed capacity of 3 (docs/architecture.md, "Why a
/// runtime dimension"): one compiled planner serves 2D and 3D maps and lattice files pick
/// their own d and q, while storage stays fixed-size (no heap allocation, no templates
/// spreading through every module).
#include <Eigen/Core>
#include <limits>
#include <string>

#include "canopy/core/error.hpp"

namespace canopy {

inline constexpr int kMaxDim = 3;
inline constexpr int kMaxOrder = 3;  ///< q: number of stored derivatives (0..q-1)
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A vector of runtime size 0..3 with inline storage.
using VecX = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDim, 1>;

/// A state: derivatives 0..q-1 of position along d axes.
class State {
 public:
  /// Zero state (2D, q = 3).
  State() : State(2, 3) {}
  /// Zero state of the given dimension (2 or 3) and order (2 or 3); throws InvalidArgument.
  State(int dim, int order);

  /// At rest at `position` (its size sets the dimension).
  static State at_rest(const VecX& position, int order);
  /// From position, velocity and (q = 3) acceleration; their sizes must agree.
  static State from(const VecX& p, const VecX& v, const VecX& a = VecX());

  int dim() const { return dim_; }
  int order() const { return order_; }

  /// Derivative k (0 = position) along `axis`.
  double& operator()(int k, int axis) { return x_(axis, k); }
  double operator()(int k, int axis) const { return x_(axis, k); }

  auto pos() { return x_.col(0).head(dim_); }
  auto pos() const { return x_.col(0).head(dim_); }
  auto vel() { return x_.col(1).head(dim_); }
  auto vel() const { return x_.col(1).head(dim_); }
  /// Acceleration (zero and not part of the state when q = 2).
  auto acc() { return x_.col(2).head(dim_); }
  auto acc() const { return x_.col(2).head(dim_); }
  /// Derivative k along all axes.
  auto derivative(int k) const { return x_.col(k).head(dim_); }
  auto derivative(int k) { return x_.col(k).head(dim_); }

  /// Raw 3x3 storage: column k is derivative k, row i is axis i; unused entries are zero.
  const Eigen::Matrix3d& raw() const { return x_; }

  bool is_finite() const;
  /// The same state with position shifted by `offset` (size dim()).
  State translated(const VecX& offset) const;
  /// Largest absolute difference over all stored components; both must have same d and q.
  double max_abs_diff(const State& other) const;

  bool operator==(const State& o) const {
    return dim_ == o.dim_ && order_ == o.order_ && x_ == o.x_;
  }

  /// "p=(1, 2) v=(0, 0) a=(0, 0)".
  std::string to_string() const;

 private:
  int dim_;
  int order_;
  Eigen::Matrix3d x_;
};

/// Per-axis box limits on the derivatives: |v_i| <= vmax, |a_i| <= amax, |j_i| <= jmax.
/// Infinity means unbounded. For q = 2 the input is acceleration, bounded by amax.
struct Limits {
  double vmax = kInf;
  double amax = kInf;
  double jmax = kInf;

  /// Bound of derivative k (1 = velocity, 2 = acceleration, 3 = jerk); +inf for k = 0.
  double of(int k) const;
  /// Throws InvalidArgument unless every bound is positive (NaN rejected).
  void validate() const;
};

/// A chain of integrators with its limits: what a state space and a primitive must respect.
struct Dynamics {
  int dim = 2;
  int order = 3;
  Limits limits;

  /// Throws InvalidArgument for d or q outside {2, 3} or bad limits.
  void validate() const;
  /// True when `s` has this d and q, is finite and respects the limits on its stored
  /// derivatives 1..q-1 within `tol` (absolute).
  bool admits(const State& s, double tol = 1e-9) const;
  /// Why `s` is not admitted ("" when it is): names the component and the bound.
  std::string why_not(const State& s, double tol = 1e-9) const;
};

}  // namespace canopy
