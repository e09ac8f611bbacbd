#include "bench_mission.hpp"

#include "bench_common.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "canopy/adaptive/adaptive_planner.hpp"
#include "canopy/core/error.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/lattice_planner.hpp"

namespace canopy::cli::bench {

SimConfig sim_config(const MissionSetup& s, int dim) {
  SimConfig c;
  c.mission.replan_period = s.replan_period;
  c.mission.budget_ms = s.budget_ms;
  c.mission.timing = TimingMode::work;
  c.mission.work.ms_per_check = s.ms_per_check;
  c.mission.robot_radius = s.robot_radius;
  c.mission.window_size = VecX::Constant(dim, s.horizon);
  c.sensor.range = s.sensor_range;
  c.map_resolution = s.resolution;
  c.max_time = s.max_time;
  c.stuck_time = s.stuck_time;
  c.validate(dim);
  return c;
}

InputSamplingOptions baseline_options(const Lattice& lat, int levels, double u_max) {
  return canopy::baseline_options(lat.params.dynamics, lat.params.rho, BaselineSpec{levels, u_max, 1.0});
}

std::unique_ptr<Planner> make_planner(const PlannerSpec& spec, const Lattice& lat, const MissionSetup&) {
  switch (spec.kind) {
    case PlannerSpec::Kind::adaptive: {
      AdaptivePlannerOptions ao;
      std::vector<std::pair<std::string, const Lattice*>> families{{"main", &lat}};
      families.insert(families.end(), spec.slower_families.begin(), spec.slower_families.end());
      return std::make_unique<AdaptivePlanner>(AdaptivePlanner::from_lattices(families, ao));
    }
    case PlannerSpec::Kind::lattice:
      return std::make_unique<LatticePlanner>(lat.graph(spec.vertices));
    case PlannerSpec::Kind::baseline:
      return std::make_unique<InputSamplingPlanner>(baseline_options(lat, spec.levels, spec.u_max));
  }
  throw InvalidArgument("bench: unknown planner kind");
}

std::vector<PlannerSpec> planner_specs(const Lattice& lat, bool fixed_members, const std::vector<int>& baseline_levels,
                                       const std::vector<std::pair<std::string, const Lattice*>>& slower_families) {
  std::vector<PlannerSpec> v;
  PlannerSpec a;
  a.kind = PlannerSpec::Kind::adaptive;
  a.name = "adaptive";
  v.push_back(a);
  if (!slower_families.empty()) {
    a.name = "adaptive-families";
    a.slower_families = slower_families;
    v.push_back(a);
  }
  if (fixed_members) {
    for (auto k : lat.family) {
      PlannerSpec l;
      l.kind = PlannerSpec::Kind::lattice;
      l.vertices = k;
      l.name = fmt::format("lattice-{}", k);
      v.push_back(l);
    }
  }
  for (int n : baseline_levels) {
    PlannerSpec b;
    b.kind = PlannerSpec::Kind::baseline;
    b.levels = n;
    const int per_axis = 2 * n + 1;
    b.name = fmt::format("input-sampling-{}x{}", per_axis, per_axis);
    v.push_back(b);
  }
  return v;
}

MissionRun fly(const World& world, const PlannerSpec& spec, const Lattice& lat, const MissionSetup& s,
               std::uint64_t seed) {
  MissionRun run;
  run.planner = spec.name;
  run.seed = seed;
  try {
    auto planner = make_planner(spec, lat, s);
    run.result = simulate(world, *planner, sim_config(s, world.dim));
  } catch (const Error& e) {
    run.error = true;
    run.result.message = e.what();
  }
  return run;
}

std::vector<PlannerSpec> select_planners(const std::vector<PlannerSpec>& specs, const std::vector<std::string>& names) {
  if (names.empty()) return specs;
  std::string known;
  for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
  for (const auto& n : names) {
    bool found = false;
    for (const auto& s : specs) found = found || s.name == n;
    if (!found) throw InvalidArgument(fmt::format("bench: --planners: no planner '{}' here (known: {})", n, known));
  }
  std::vector<PlannerSpec> out;
  for (const auto& s : specs)
    for (const auto& n : names)
      if (s.name == n) {
        out.push_back(s);
        break;
      }
  return out;
}

std::vector<std::pair<std::string, const Lattice*>> SlowerFamilies::refs() const {
  std::vector<std::pair<std::string, const Lattice*>> v;
  for (std::size_t i = 0; i < lattices.size(); ++i) v.emplace_back(names[i], &lattices[i]);
  return v;
}

SlowerFamilies load_slower_families(const std::vector<std::string>& paths, const Lattice& main, bool quiet) {
  SlowerFamilies f;
  const Dynamics& d0 = main.params.dynamics;
  for (const auto& path : paths) {
    Lattice lat = load_lattice_or_build(path, quiet);
    const Dynamics& d = lat.params.dynamics;
    if (d.dim != d0.dim)
      throw FormatError(path, "dim", fmt::format("slower family is {}D but the main lattice is {}D", d.dim, d0.dim));
    if (d.order != d0.order)
      throw FormatError(path, "order",
                        fmt::format("slower family has order q = {} but the main lattice q = {}", d.order, d0.order));
    f.lattices.push_back(std::move(lat));
    f.names.push_back(std::filesystem::path(path).stem().string());
  }
  return f;
}

std::vector<double> distance_on_grid(const SimResult& r, const std::vector<double>& grid) {
  std::vector<double> out(grid.size(), std::nan(""));
  if (r.trajectory.empty() || r.goal.size() == 0) return out;
  std::size_t j = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    while (j + 1 < r.trajectory.size() && r.trajectory[j + 1].t <= grid[i] && r.trajectory[j + 1].t <= r.mission_time + 1e-9)
      ++j;
    out[i] = (VecX(r.trajectory[j].state.pos()) - r.goal).norm();
  }
  return out;
}

std::vector<double> dispersion_on_grid(const SimResult& r, const std::vector<double>& grid) {
  std::vector<double> out(grid.size(), std::nan(""));
  if (r.log.empty()) return out;
  std::size_t j = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (grid[i] > r.mission_time + 1e-9) break;
    while (j + 1 < r.log.size() && r.log[j + 1].record.time <= grid[i]) ++j;
    out[i] = r.log[j].dispersion;
  }
  return out;
}

}  // namespace canopy::cli::bench
