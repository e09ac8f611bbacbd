#include "canopy/experiments/lattice_info.hpp"

#include <cmath>

namespace canopy {

namespace {

using nlohmann::json;

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json params_json(const LatticeParams& p) {
  const auto& l = p.dynamics.limits;
  return json{{"dim", p.dynamics.dim},
              {"order", p.dynamics.order},
              {"vmax", l.vmax},
              {"amax", l.amax},
              {"jmax", number_or_null(l.jmax)},
              {"rho", p.rho},
              {"max_duration", p.max_duration},
              {"pmax", p.pmax},
              {"tiled", p.tiled},
              {"dispersion", to_string(p.dispersion)},
              {"samples", p.samples},
              {"seed", p.seed},
              {"edge_factor", p.edge_factor},
              {"software_version", p.software_version}};
}

}  // namespace

json lattice_info_json(const Lattice& lat) {
  json list = json::array();
  for (double d : lat.dispersion_list) list.push_back(number_or_null(d));
  json family = json::array();
  for (const auto k : lat.family) {
    if (k < 1 || k > lat.vertices.size() || k > lat.dispersion_list.size()) continue;
    const auto e = lat.num_edges(k);
    family.push_back({{"vertices", k},
                      {"dispersion", number_or_null(lat.dispersion(k))},
                      {"edges", e},
                      {"mean_degree", static_cast<double>(e) / static_cast<double>(k)}});
  }
  const double disp = lat.dispersion_list.empty() ? kInf : lat.dispersion_list.back();
  return json{{"vertices", lat.vertices.size()},
              {"dispersion", number_or_null(disp)},
              {"dispersion_list", list},
              {"family", family},
              {"default_member", lat.default_member()},
              {"edges", lat.edges.size()},
              {"polynomials", !lat.segments.empty()},
              {"searchable", lat.unsearchable_reason.empty()},
              {"unsearchable_reason", lat.unsearchable_reason},
              {"origin", lat.origin},
              {"num_seeds", lat.num_seeds},
              {"reduction_delta", lat.redundant.empty() ? json(nullptr) : json(lat.reduction_delta)},
              {"seeds", json::parse(lat.seeds.to_json())},
              {"params", params_json(lat.params)}};
}

}  // namespace canopy
