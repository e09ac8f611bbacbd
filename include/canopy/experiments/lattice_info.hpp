#pragma once
/// @file What `canopy lattice info --json` prints and Python's Lattice.info() returns: the
/// parameters, the dispersion list, the family and the edge counts of a lattice.
#include <nlohmann/json.hpp>

#include "canopy/lattice/lattice.hpp"

namespace canopy {

/// {vertices, dispersion, dispersion_list, family: [{vertices, dispersion, edges, mean_degree}],
/// default_member, edges, polynomials, searchable, unsearchable_reason, origin, num_seeds,
/// reduction_delta (null without control-set reduction), seeds, params: {dim, order, vmax,
/// amax, jmax, rho, max_duration, pmax, tiled, dispersion, samples, seed, edge_factor,
/// software_version}}; infinite values are null.
nlohmann::json lattice_info_json(const Lattice& lattice);

}  // namespace canopy
