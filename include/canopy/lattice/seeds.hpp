#pragma once
/// @file Seed states: chosen states that enter the lattice before the greedy minimum-dispersion
/// fill (docs/architecture.md, "Seed states"). The quasi-random fill almost never picks a
/// zero-acceleration cruise state or a slow state, so without seeds a plan can neither fly
/// straight at cruise speed nor arrive slowly. Seeds are placed at the tile centre (position
/// zero); the greedy fill continues from them, and the recorded dispersion after every vertex
/// stays the exact sup over the dense samples.
///
///   seeds:
///     cruise: {speeds: [2, 3.5], fractions: [0.98], headings: 16}   # zero acceleration, speed along each heading
///     braking: {speeds: [2, 4], headings: 8, deceleration: 1.5}
///     states: [[0, 0, 1, 0, 0, 0]]                      # user-listed p, v (, a) per axis
///
/// Headings: in 2D `headings` evenly spaced directions starting along +x; in 3D 6 (the axes),
/// 18 (axes and face diagonals) or 26 (every direction of {-1, 0, 1}^3). A speed beyond the
/// per-axis box along a heading is clipped to the box (.inf: the fastest cruise that way).
/// Braking states move at the speed along the heading with acceleration -deceleration along
/// it (clipped per axis to amax). The rest state is always vertex 0 and is not listed.
#include <string>
#include <vector>

#include "canopy/core/state.hpp"

namespace canopy {

struct HeadingSet {
  std::vector<double> speeds;  ///< [m/s] along each heading; +inf: the box edge
  /// Speeds as fractions (0, 1] of the box-edge speed along each heading (0.98: just below the
  /// edge; a state exactly at vmax can only be reached by primitives that stay at vmax, since
  /// any overshoot breaks the limit, so its edges from slower states are few and expensive).
  std::vector<double> fractions;
  int headings = 0;
  double deceleration = 0;     ///< braking only [m/s^2]
  bool empty() const { return (speeds.empty() && fractions.empty()) || headings == 0; }
};

struct SeedSpec {
  HeadingSet cruise;
  HeadingSet braking;
  std::vector<State> states;  ///< user-listed (any position)
  bool empty() const { return cruise.empty() && braking.empty() && states.empty(); }
  /// Throws InvalidArgument naming the bad field (headings not allowed in this dimension,
  /// non-positive speeds, a listed state outside the limits or of the wrong size).
  void validate(const Dynamics& dyn) const;
  /// Canonical text (stored in lattice files, part of the cache key through the config).
  std::string to_json() const;
  static SeedSpec from_json(const std::string& text, const Dynamics& dyn);
};

/// Unit directions of a heading set: 2D evenly spaced from +x; 3D 6, 18 or 26 cube directions.
/// Throws InvalidArgument for a count that the dimension does not support.
std::vector<VecX> heading_directions(int dim, int headings);

/// The seed states in build order (cruise by speed then heading, braking likewise, then the
/// listed ones), without the rest state and without duplicates (after clipping to the box).
std::vector<State> seed_states(const SeedSpec& spec, const Dynamics& dyn);

}  // namespace canopy
