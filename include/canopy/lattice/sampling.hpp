#pragma once
/// @file Dense samples of the lattice state space: a seeded, scrambled Halton sequence over the
/// state box [-pmax, pmax]^d x [-vmax, vmax]^d (x [-amax, amax]^d for q = 3), filtered by the
/// viability rule (docs/architecture.md, "Viable samples").
#include <cstdint>
#include <vector>

#include "canopy/bvp/bvp.hpp"
#include "canopy/lattice/graph.hpp"

namespace canopy {

/// Halton sequence in up to 16 dimensions (bases: the first primes) with random digit
/// permutations (one independent permutation per dimension and digit position, drawn from
/// `seed` with a portable generator), so the points are equidistributed like Halton's but
/// without the correlation between high bases, and identical on every platform.
class ScrambledHalton {
 public:
  /// Throws InvalidArgument unless 1 <= dims <= 16.
  ScrambledHalton(int dims, std::uint64_t seed);
  int dims() const { return dims_; }
  /// Point `index` (0, 1, 2, ...) in [0, 1)^dims, written to out[0..dims).
  void point(std::uint64_t index, double* out) const;

 private:
  int dims_;
  std::vector<int> base_;
  std::vector<int> levels_;
  std::vector<std::vector<std::uint8_t>> perm_;  ///< perm_[dim][level * base + digit]
};

/// Portable 64-bit mixer (splitmix64): the seeded random source of the lattice module.
std::uint64_t splitmix64(std::uint64_t& state);

/// Maps a point of [0, 1)^(d q) to the state box of `params` (positions first, then
/// velocities, then accelerations).
State state_from_unit(const LatticeParams& params, const double* u);

/// The zero state of each tile around the origin (3^d of them when tiled, else one):
/// the anchors of the viability rule.
std::vector<State> rest_anchors(const LatticeParams& params);

/// The viability rule: a sample x is viable when some anchor a (zero state of a neighbouring
/// tile) has a feasible primitive x -> a and some anchor a' one a' -> x (for `symmetric`
/// dispersion: one anchor both ways). Every viable sample then has finite dispersion
/// distance to the zero-state vertex alone, so every prefix of the greedy order is finite.
bool is_viable(const BvpSolver& solver, const LatticeParams& params, const std::vector<State>& anchors,
               const State& x);

struct DenseSamples {
  std::vector<State> states;       ///< the viable samples, in sequence order
  std::uint64_t candidates = 0;    ///< Halton points drawn
  std::uint64_t excluded = 0;      ///< points dropped by the viability rule
};

/// The first `count` viable points of the scrambled Halton sequence of `seed` (parallel over
/// candidates, deterministic). Throws Error when fewer than `count` viable points are found
/// among 50 x count candidates (limits that leave almost nothing viable).
DenseSamples dense_samples(const LatticeParams& params, const BvpSolver& solver, std::uint64_t count,
                           std::uint64_t seed);

}  // namespace canopy
