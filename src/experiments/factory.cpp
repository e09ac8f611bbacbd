#include "canopy/experiments/factory.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "canopy/adaptive/adaptive_planner.hpp"
#include "canopy/core/error.hpp"
#include "canopy/lattice/config.hpp"

namespace canopy {

namespace {

void need_lattices(const PlannerSpec& spec) {
  if (spec.lattices.empty())
    throw InvalidArgument(fmt::format("the {} planner needs a lattice (the mission's lattices, or --lattice)",
                                      to_string(spec.kind)));
}

}  // namespace

LatticePlannerOptions lattice_planner_options(const PlannerSpec& spec) {
  LatticePlannerOptions o;
  if (spec.check == CheckMode::eager) o.lazy = false;
  if (spec.check == CheckMode::lazy) o.lazy = true;
  o.epsilon = spec.epsilon;
  o.cost_to_go = spec.cost_to_go;
  o.world_anchor = spec.world_anchor;
  if (spec.root_primitives) o.root_primitives = spec.baseline;
  return o;
}

InputSamplingOptions baseline_planner_options(const PlannerSpec& spec, LatticeProvider& lattices) {
  need_lattices(spec);
  const auto lat = lattices.get(spec.lattices.front());
  InputSamplingOptions o = baseline_options(lat->params.dynamics, lat->params.rho, spec.baseline);
  o.epsilon = spec.epsilon;
  o.lazy = spec.check == CheckMode::lazy;  // the same checking as the lattice planners of the spec
  return o;
}

std::unique_ptr<Planner> make_planner(const PlannerSpec& spec, LatticeProvider& lattices) {
  need_lattices(spec);
  switch (spec.kind) {
    case PlannerKind::adaptive: {
      AdaptivePlannerOptions ao;
      ao.params = spec.adaptive;
      ao.lattice = lattice_planner_options(spec);
      std::vector<std::shared_ptr<const Lattice>> held;
      std::vector<std::pair<std::string, const Lattice*>> families;
      for (const auto& path : spec.lattices) {
        held.push_back(lattices.get(path));
        families.emplace_back(std::filesystem::path(path).stem().string(), held.back().get());
      }
      return std::make_unique<AdaptivePlanner>(AdaptivePlanner::from_lattices(families, ao));
    }
    case PlannerKind::lattice: {
      const auto lat = lattices.get(spec.lattices.front());
      const std::size_t k = spec.vertices ? spec.vertices : lat->default_member();
      if (k < 1 || k > lat->vertices.size())
        throw InvalidArgument(fmt::format("vertices {}: the lattice {} has {} vertices", k, spec.lattices.front(),
                                          lat->vertices.size()));
      return LatticePlanner::for_member(*lat, k, lattice_planner_options(spec));
    }
    case PlannerKind::input_sampling:
      return std::make_unique<InputSamplingPlanner>(baseline_planner_options(spec, lattices));
  }
  throw InvalidArgument("unknown planner kind");
}

Dynamics lattice_dynamics(const std::string& path, LatticeProvider& lattices) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if ((ext == ".yaml" || ext == ".yml") && std::filesystem::exists(path)) return read_build_config(path).params.dynamics;
  return lattices.get(path)->params.dynamics;
}

void check_planner_dimension(const PlannerSpec& spec, LatticeProvider& lattices, int dim) {
  for (const auto& path : spec.lattices) {
    const int d = lattice_dynamics(path, lattices).dim;
    if (d != dim) throw FormatError(path, "dim", fmt::format("lattice is {}D but the world is {}D", d, dim));
    if (spec.kind != PlannerKind::adaptive) break;  // the others use the first lattice only
  }
}

}  // namespace canopy
