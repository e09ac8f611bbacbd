#pragma once
/// @file Control-set reduction (after Pivtoraiko and Kelly's minimal control sets): an edge of a
/// family member is redundant when a path of two other edges of that member, each no more
/// expensive than it, joins the same two states within (1 + delta) of its cost. Edges are
/// decided in increasing cost and a replacement may use only edges already kept, so every
/// dropped edge keeps a kept two-edge replacement: an optimal path of the full member maps to a
/// path of the reduced member at most (1 + delta) as expensive in free space (in clutter the
/// replacement may collide where the edge would not: that is the price of the smaller degree).
#include <cstdint>
#include <vector>

#include "canopy/lattice/lattice.hpp"

namespace canopy {

/// What the reduction did to one member.
struct ReductionReport {
  std::size_t vertices = 0;
  std::size_t edges_before = 0, edges_after = 0;
  double mean_degree_before = 0, mean_degree_after = 0;
  /// Over the dropped edges: replacement cost / edge cost (each <= 1 + delta).
  double mean_cost_ratio = 1, max_cost_ratio = 1;
  double seconds = 0;
};

/// Marks, for every family member f of `lattice` (index into lattice.family), the edges that are
/// redundant in it (bit f of lattice.redundant[e]); delta >= 0. Deterministic (ties in cost are
/// broken by edge index). Returns one report per family member. Throws InvalidArgument for a
/// negative delta or more than 16 family members.
std::vector<ReductionReport> reduce_control_sets(Lattice& lattice, double delta);

}  // namespace canopy
