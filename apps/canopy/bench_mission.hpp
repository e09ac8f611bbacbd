#pragma once
/// @file Shared pieces of the mission suites (forest-mission, density-sweep): the planners
/// under comparison, all behind the same Planner interface and the same mission settings
/// (speed limit, horizon, replan rate, budget), and one simulated mission per (planner, world).
#include <memory>
#include <string>
#include <vector>

#include "canopy/lattice/lattice.hpp"
#include "canopy/map/world.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/planner.hpp"
#include "canopy/sim/simulator.hpp"

namespace canopy::cli::bench {

/// Mission settings shared by every planner of a comparison.
struct MissionSetup {
  double replan_period = 0.25;  ///< [s]
  double budget_ms = 100;       ///< per replan
  double ms_per_check = 1e-4;   ///< work timing: stated cost of one point query [ms]
  double horizon = 20;          ///< local window side [m]
  double sensor_range = 10;     ///< [m]
  double resolution = 0.1;      ///< [m]
  double robot_radius = 0.3;    ///< [m]
  double max_time = 120;        ///< [s]
  double stuck_time = 20;       ///< [s]
};
SimConfig sim_config(const MissionSetup& s, int dim);

/// One planner of a comparison.
struct PlannerSpec {
  enum class Kind { adaptive, lattice, baseline } kind = Kind::adaptive;
  std::string name;           ///< the `planner` column
  std::size_t vertices = 0;   ///< lattice: family member
  int levels = 1;             ///< baseline: 2n+1 input levels per axis
  double u_max = 2.0;         ///< baseline: largest input per axis
  /// adaptive: families after the main lattice's (slower speed limits, for when no member of
  /// the main family serves); the lattices are shared, owned by the suite.
  std::vector<std::pair<std::string, const Lattice*>> slower_families;
};
/// The input-sampling baseline at the lattice's d, q, limits and rho with 2n+1 = 2 `levels` + 1
/// inputs per axis. The largest input is `u_max`, capped so that one primitive from rest stays
/// within amax (acceleration input: amax; jerk input: amax / dt) — above that every primitive
/// but the zero input breaks the limit and the planner cannot leave its start.
InputSamplingOptions baseline_options(const Lattice& lat, int levels, double u_max);

/// The planner of `spec`: lattices from `lat` (shared graphs), the baseline of
/// `baseline_options`.
std::unique_ptr<Planner> make_planner(const PlannerSpec& spec, const Lattice& lat, const MissionSetup& s);

/// Adaptive, then (when `slower_families` is not empty) "adaptive-families" with those families
/// after the main one, then every fixed family member (sparsest first), then the baseline at
/// `levels`.
std::vector<PlannerSpec> planner_specs(const Lattice& lat, bool fixed_members, const std::vector<int>& baseline_levels,
                                       const std::vector<std::pair<std::string, const Lattice*>>& slower_families = {});

/// What a suite keeps of one mission.
struct MissionRun {
  std::string planner;
  std::uint64_t seed = 0;
  double density_param = 0;  ///< suite-specific (e.g. the target corridor width)
  SimResult result;
  bool error = false;        ///< the simulation threw (message in result.message)
};
MissionRun fly(const World& world, const PlannerSpec& spec, const Lattice& lat, const MissionSetup& s,
               std::uint64_t seed);

/// The specs whose names are in `names` (all when empty), in the order of `specs`; an unknown
/// name is an InvalidArgument that lists the known ones.
std::vector<PlannerSpec> select_planners(const std::vector<PlannerSpec>& specs, const std::vector<std::string>& names);

/// The lattices of `--slower-family` (files or build configs), loaded once and shared by every
/// run; each must have the main lattice's dimension and order.
struct SlowerFamilies {
  std::vector<Lattice> lattices;
  std::vector<std::string> names;  ///< file stems
  std::vector<std::pair<std::string, const Lattice*>> refs() const;
};
SlowerFamilies load_slower_families(const std::vector<std::string>& paths, const Lattice& main, bool quiet);

/// Distance to goal at each time of `grid` (held at its last value after the mission ends).
std::vector<double> distance_on_grid(const SimResult& r, const std::vector<double>& grid);
/// Dispersion of the graph in use at each time of `grid` (NaN for non-lattice planners).
std::vector<double> dispersion_on_grid(const SimResult& r, const std::vector<double>& grid);

}  // namespace canopy::cli::bench
