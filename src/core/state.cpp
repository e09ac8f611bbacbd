#include "canopy/core/state.hpp"

#include <cmath>
#include <fmt/format.h>

namespace canopy {

State::State(int dim, int order) : dim_(dim), order_(order), x_(Eigen::Matrix3d::Zero()) {
  if (dim < 2 || dim > kMaxDim) throw InvalidArgument(fmt::format("state dimension must be 2 or 3, got {}", dim));
  if (order < 2 || order > kMaxOrder) throw InvalidArgument(fmt::format("state order q must be 2 or 3, got {}", order));
}

State State::at_rest(const VecX& position, int order) {
  State s(static_cast<int>(position.size()), order);
  s.pos() = position;
  return s;
}

State State::from(const VecX& p, const VecX& v, const VecX& a) {
  const int d = static_cast<int>(p.size());
  if (v.size() != d) throw InvalidArgument(fmt::format("velocity has {} components, position {}", v.size(), d));
  if (a.size() != 0 && a.size() != d)
    throw InvalidArgument(fmt::format("acceleration has {} components, position {}", a.size(), d));
  State s(d, a.size() == 0 ? 2 : 3);
  s.pos() = p;
  s.vel() = v;
  if (a.size() != 0) s.acc() = a;
  return s;
}

bool State::is_finite() const { return x_.allFinite(); }

State State::translated(const VecX& offset) const {
  if (offset.size() != dim_) throw InvalidArgument("translation offset has the wrong dimension");
  State s = *this;
  s.pos() += offset;
  return s;
}

double State::max_abs_diff(const State& other) const {
  if (dim_ != other.dim_ || order_ != other.order_) return kInf;
  return (x_ - other.x_).cwiseAbs().maxCoeff();
}

std::string State::to_string() const {
  static const char* names[] = {"p", "v", "a"};
  std::string out;
  for (int k = 0; k < order_; ++k) {
    if (k) out += ' ';
    out += names[k];
    out += "=(";
    for (int i = 0; i < dim_; ++i) out += fmt::format("{}{:.6g}", i ? ", " : "", x_(i, k));
    out += ')';
  }
  return out;
}

double Limits::of(int k) const {
  switch (k) {
    case 0: return kInf;
    case 1: return vmax;
    case 2: return amax;
    case 3: return jmax;
    default: return kInf;
  }
}

void Limits::validate() const {
  const double v[] = {vmax, amax, jmax};
  const char* n[] = {"vmax", "amax", "jmax"};
  for (int i = 0; i < 3; ++i)
    if (!(v[i] > 0)) throw InvalidArgument(fmt::format("limit {} must be positive, got {}", n[i], v[i]));
}

void Dynamics::validate() const {
  if (dim < 2 || dim > kMaxDim) throw InvalidArgument(fmt::format("dimension must be 2 or 3, got {}", dim));
  if (order < 2 || order > kMaxOrder) throw InvalidArgument(fmt::format("order q must be 2 or 3, got {}", order));
  limits.validate();
}

std::string Dynamics::why_not(const State& s, double tol) const {
  if (s.dim() != dim || s.order() != order)
    return fmt::format("state has d={} q={}, the dynamics d={} q={}", s.dim(), s.order(), dim, order);
  if (!s.is_finite()) return "state is not finite";
  static const char* names[] = {"position", "velocity", "acceleration"};
  for (int k = 1; k < order; ++k) {
    const double bound = limits.of(k);
    for (int i = 0; i < dim; ++i)
      if (std::abs(s(k, i)) > bound + tol)
        return fmt::format("{} {:.6g} on axis {} exceeds the limit {:.6g}", names[k], s(k, i), i, bound);
  }
  return "";
}

bool Dynamics::admits(const State& s, double tol) const { return why_not(s, tol).empty(); }

}  // namespace canopy
