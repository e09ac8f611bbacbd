#pragma once
/// @file A whole nested minimum-dispersion family, as built or loaded from a lattice file.
///
/// The vertices are in greedy order: the member with k vertices is the first k of them, with
/// dispersion dispersion_list[k-1], and the edges among them of cost <= edge_factor * that
/// dispersion. `edges` holds every edge any member needs (i.e. cost <= edge_factor x the
/// dispersion of the smallest finite-dispersion prefix containing both ends).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canopy/lattice/graph.hpp"
#include "canopy/lattice/seeds.hpp"

namespace canopy {

struct StoredEdge {
  std::uint32_t from = 0;  ///< vertex in tile 0
  std::uint32_t to = 0;    ///< vertex in tile `tile`
  TileOffset tile{0, 0, 0};
  double cost = 0;
  double duration = 0;
};

class Lattice {
 public:
  LatticeParams params;
  std::vector<State> vertices;          ///< greedy order; vertices[0] is the zero state
  std::vector<double> dispersion_list;  ///< after each vertex; +inf while some sample is unreachable
  std::vector<StoredEdge> edges;        ///< sorted by (from, to, tile)
  std::vector<std::uint32_t> family;    ///< vertex counts of the members planners use (ascending)
  std::uint32_t default_vertices = 0;   ///< the default member's vertex count (a family member); 0: the middle one
  /// Control-set reduction (reduction.hpp): bit f of redundant[e] marks edge e redundant in
  /// family member f (`family[f]` vertices); empty when the lattice was not reduced.
  std::vector<std::uint16_t> redundant;
  double reduction_delta = 0;  ///< the delta of the reduction (when `redundant` is set)
  /// Seed states: vertices 1..num_seeds were placed from `seeds` before the greedy fill.
  std::uint32_t num_seeds = 0;
  SeedSpec seeds;
  /// Stored polynomials, parallel to `edges` (empty: recomputed from the BVP on demand).
  std::vector<PolySegment> segments;
  /// Non-empty when the lattice can be inspected but not searched (an imported cost-only
  /// lattice, e.g. the authors' EuclideanMotionPrimitive edges): graph() and
  /// graph_for_dispersion() throw InvalidArgument with this reason instead of re-solving.
  std::string unsearchable_reason;
  /// Where the lattice came from when not built by canopy (e.g. "authors JSON: FILE"); "" otherwise.
  std::string origin;

  /// The member made of the first k vertices; throws InvalidArgument when k is out of range
  /// or its dispersion is infinite. Polynomials come from `segments` or are re-solved. A family
  /// member of a reduced lattice leaves out its redundant edges unless `full`.
  LatticeGraphPtr graph(std::size_t k, bool full = false) const;
  /// The member with the fewest vertices whose dispersion is <= target; throws when none is.
  LatticeGraphPtr graph_for_dispersion(double target) const;
  /// Fewest vertices with dispersion <= target (nullopt when none).
  std::optional<std::size_t> vertices_for_dispersion(double target) const;
  /// The default member: `default_vertices` when set, else the middle one of `family` (or all
  /// vertices when `family` is empty).
  std::size_t default_member() const;
  /// Dispersion of the first k vertices.
  double dispersion(std::size_t k) const { return dispersion_list.at(k - 1); }
  /// Number of edges of member k (after the reduction, unless `full`).
  std::size_t num_edges(std::size_t k, bool full = false) const;
  /// The mask bit of member k in `redundant` (0 when k is no family member or not reduced).
  std::uint16_t reduction_bit(std::size_t k) const;
};

}  // namespace canopy
