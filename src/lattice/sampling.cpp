#include "canopy/lattice/sampling.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace canopy {

namespace {
constexpr int kPrimes[16] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

ScrambledHalton::ScrambledHalton(int dims, std::uint64_t seed) : dims_(dims) {
  if (dims < 1 || dims > 16) throw InvalidArgument(fmt::format("Halton dimension must be 1..16, got {}", dims));
  std::uint64_t rng = seed ^ 0x5ca1ab1e0ddba11ull;
  for (int j = 0; j < dims; ++j) {
    const int b = kPrimes[j];
    // Enough digit positions that b^-levels is below double resolution.
    const int levels = static_cast<int>(std::ceil(53.0 / std::log2(static_cast<double>(b))));
    base_.push_back(b);
    levels_.push_back(levels);
    std::vector<std::uint8_t> perm(static_cast<std::size_t>(levels * b));
    for (int l = 0; l < levels; ++l) {
      std::uint8_t* p = perm.data() + l * b;
      for (int k = 0; k < b; ++k) p[k] = static_cast<std::uint8_t>(k);
      for (int k = b - 1; k > 0; --k) {  // Fisher-Yates with a portable generator
        const auto r = static_cast<int>(splitmix64(rng) % static_cast<std::uint64_t>(k + 1));
        std::swap(p[k], p[r]);
      }
    }
    perm_.push_back(std::move(perm));
  }
}

void ScrambledHalton::point(std::uint64_t index, double* out) const {
  for (int j = 0; j < dims_; ++j) {
    const int b = base_[j];
    const std::uint8_t* perm = perm_[j].data();
    const double inv = 1.0 / b;
    double scale = inv, x = 0;
    std::uint64_t n = index;
    for (int l = 0; l < levels_[j]; ++l) {
      const auto digit = static_cast<int>(n % static_cast<std::uint64_t>(b));
      n /= static_cast<std::uint64_t>(b);
      x += perm[l * b + digit] * scale;
      scale *= inv;
    }
    out[j] = std::min(x, 1.0 - 1e-16);
  }
}

State state_from_unit(const LatticeParams& params, const double* u) {
  const int d = params.dynamics.dim, q = params.dynamics.order;
  State s(d, q);
  const double bound[3] = {params.pmax, params.dynamics.limits.vmax, params.dynamics.limits.amax};
  for (int k = 0; k < q; ++k)
    for (int i = 0; i < d; ++i) s(k, i) = bound[k] * (2.0 * u[k * d + i] - 1.0);
  return s;
}

std::vector<State> rest_anchors(const LatticeParams& params) {
  const int d = params.dynamics.dim;
  std::vector<State> out;
  if (!params.tiled) {
    out.emplace_back(d, params.dynamics.order);
    return out;
  }
  const int n = d == 2 ? 9 : 27;
  for (int t = 0; t < n; ++t) {
    State s(d, params.dynamics.order);
    int r = t;
    for (int i = 0; i < d; ++i) {
      s(0, i) = 2.0 * params.pmax * (r % 3 - 1);
      r /= 3;
    }
    out.push_back(s);
  }
  // Nearest first: the centre tile, then the others (early exit usually on the first).
  std::stable_sort(out.begin(), out.end(), [](const State& a, const State& b) {
    return a.pos().cwiseAbs().sum() < b.pos().cwiseAbs().sum();
  });
  return out;
}

bool is_viable(const BvpSolver& solver, const LatticeParams& params, const std::vector<State>& anchors,
               const State& x) {
  if (!solver.dynamics().admits(x)) return false;
  if (params.dispersion == DispersionKind::symmetric) {
    for (const auto& a : anchors)
      if (solver.solve(x, a).ok() && solver.solve(a, x).ok()) return true;
    return false;
  }
  bool out = false, in = false;
  for (const auto& a : anchors)
    if (solver.solve(x, a).ok()) {
      out = true;
      break;
    }
  if (!out) return false;
  for (const auto& a : anchors)
    if (solver.solve(a, x).ok()) {
      in = true;
      break;
    }
  return in;
}

DenseSamples dense_samples(const LatticeParams& params, const BvpSolver& solver, std::uint64_t count,
                           std::uint64_t seed) {
  const int d = params.dynamics.dim, q = params.dynamics.order;
  const ScrambledHalton halton(d * q, seed);
  const auto anchors = rest_anchors(params);
  DenseSamples out;
  out.states.reserve(count);
  const std::uint64_t cap = 50 * count + 1000;
  std::uint64_t next = 0;
  while (out.states.size() < count) {
    if (next >= cap)
      throw Error(fmt::format("only {} of {} Halton candidates are viable for these limits (wanted {} samples)",
                              out.states.size(), next, count));
    // A batch sized from the viable fraction so far (parallel; kept in sequence order).
    const std::uint64_t missing = count - out.states.size();
    const double frac = next == 0 ? 1.0 : std::max(0.02, static_cast<double>(out.states.size()) / next);
    const std::uint64_t batch = std::min<std::uint64_t>(cap - next, static_cast<std::uint64_t>(missing / frac * 1.1) + 64);
    std::vector<State> cand(batch);
    std::vector<std::uint8_t> ok(batch, 0);
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, batch, 64), [&](const tbb::blocked_range<std::uint64_t>& r) {
      double u[16];
      for (auto i = r.begin(); i != r.end(); ++i) {
        halton.point(next + i, u);
        cand[i] = state_from_unit(params, u);
        ok[i] = is_viable(solver, params, anchors, cand[i]) ? 1 : 0;
      }
    });
    for (std::uint64_t i = 0; i < batch && out.states.size() < count; ++i) {
      ++out.candidates;
      if (ok[i]) out.states.push_back(cand[i]);
      else ++out.excluded;
    }
    next += batch;
  }
  return out;
}

}  // namespace canopy
