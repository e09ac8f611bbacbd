#pragma once
/// @file The lattice build config (YAML, docs/formats.md "Lattice build config (YAML)").
///
///   dim: 2                 # 2 or 3
///   order: 3               # q: 3 = (p, v, a) with jerk input, 2 = (p, v) with acceleration input
///   vmax: 5                # per-axis limits [m/s], [m/s^2], [m/s^3] (jmax optional, default .inf)
///   amax: 3
///   rho: 10                # BVP time weight
///   max_duration: 20       # longest primitive [s] (optional, default 20)
///   pmax: 4                # positions in [-pmax, pmax]^d; tile period 2 pmax
///   tiled: true
///   dispersion: both_ways  # to_graph | symmetric | both_ways
///   samples: 12000         # viable dense samples
///   seed: 1
///   edge_factor: 2         # optional, default 2
///   max_vertices: 1000
///   family: [50, 100, 200, 500, 1000]
///   store_polynomials: true  # optional: keep the edges' polynomials in the lattice
///   control_set_delta: 0.1  # optional: drop edges two others replace within (1 + delta) (reduction.hpp)
///   seeds:                 # optional: states placed before the greedy fill (seeds.hpp)
///     cruise: {speeds: [2, 3.5, .inf], headings: 16}
///     braking: {speeds: [2, 4], headings: 8, deceleration: 1.5}
///     states: [[0, 0, 1, 0, 0, 0]]
///   description: "..."     # optional free text
///
/// Every field is checked; unknown keys are rejected.
#include <cstdint>
#include <string>
#include <vector>

#include "canopy/lattice/graph.hpp"
#include "canopy/lattice/seeds.hpp"

namespace canopy {

struct BuildConfig {
  LatticeParams params;               ///< samples, seed, limits, ... (software_version filled by the builder's caller)
  std::uint32_t max_vertices = 0;     ///< vertices to select (the whole family's largest member at most)
  std::vector<std::uint32_t> family;  ///< vertex counts of the members planners use (strictly ascending)
  std::string source;                 ///< file the config was read from ("" when built in code)
  std::string description;
  bool store_polynomials = true;      ///< keep every edge's polynomial in Lattice::segments
  SeedSpec seeds;                     ///< states selected right after the rest state
  std::uint32_t default_member = 0;   ///< the member plans use unless told; 0: the middle one of `family`
  double control_set_delta = -1;      ///< >= 0: reduce every family member's control set (reduction.hpp); < 0: off

  /// Throws FormatError(source, field, problem) on any inconsistent value.
  void validate() const;
};

/// Reads and validates a build config; FormatError "file: field: problem" for a missing,
/// malformed, out-of-range or unknown field.
BuildConfig read_build_config(const std::string& path);
/// Same from YAML text; `source` names it in error messages.
BuildConfig parse_build_config(const std::string& yaml_text, const std::string& source);

}  // namespace canopy
