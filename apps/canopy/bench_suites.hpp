#pragma once
/// @file The experiment suites of `canopy bench` (one bench_*.cpp each) and their
/// parameters; the defaults are the documented full-size experiments (docs/results.md).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "bench_mission.hpp"
#include "canopy/map/generators.hpp"

namespace canopy::cli::bench {

/// dispersion-sweep: the paper's Figure 2.
struct DispersionSweepParams {
  std::string default_lattice = "data/lattices/fig2.yaml";
  double world_size = 60;  ///< square world [0, size]^2 [m]
  std::array<double, 2> start{5, 10}, goal{55, 50};
  double goal_tolerance = 1.0;  ///< [m]
  int obstacles = 40;
  double size_min = 1.0, size_max = 4.0;  ///< box side [m]
  double spacing = 2.0;                   ///< least gap between obstacles (bounding circles) [m]
  bool cylinders = false;
  double clear_radius = 2.0;  ///< no obstacle within this of start and goal [m]
  double resolution = 0.1;    ///< map cell [m]
  double robot_radius = 0.3;  ///< [m]
  std::uint64_t work_budget = 20'000'000;  ///< collision checks per plan (deterministic budget)
  bool lazy = false;
};
/// The obstacle field of map `seed`.
ObstacleFieldConfig dispersion_sweep_field(const DispersionSweepParams& p, std::uint64_t seed);
int run_dispersion_sweep(const SuiteOptions& o, const DispersionSweepParams& p);

/// speed: the micro-benchmarks in one table.
struct SpeedParams {
  std::string reference_dir;  ///< the authors' data (trees_dispersion_0.6.yaml); "" = not searched
  std::string small_config = "data/lattices/test2d.yaml";  ///< the lattice-build benchmark
  int repeats = 0;  ///< 0: the default of each benchmark (--seeds scales it)
};
int run_speed(const SuiteOptions& o, const SpeedParams& p);

/// forest-mission: the paper's Figure 5.
struct ForestMissionParams {
  std::string default_lattice = "data/lattices/fig2.yaml";
  double length = 100, width = 20;  ///< forest [0, length] x [0, width] [m]; sparse half first
  double sparse_corridor = 8.13, dense_corridor = 1.91;  ///< average corridor width of each half [m]
  std::vector<int> baseline_levels{1};  ///< input-sampling baseline(s): n, 2n+1 levels per axis
  std::vector<std::string> slower_families;  ///< lattices of an extra "adaptive-families" planner
  std::vector<std::string> planners;         ///< run only these (names as in runs.csv); empty: all
  MissionSetup mission;
};
ForestConfig forest_mission_world(const ForestMissionParams& p, std::uint64_t seed);
int run_forest_mission(const SuiteOptions& o, const ForestMissionParams& p);

/// density-sweep: success and speed against forest density.
struct DensitySweepParams {
  std::string default_lattice = "data/lattices/fig2.yaml";
  std::vector<double> corridors{12, 8.13, 5, 3.5, 2.5, 1.91, 1.5};  ///< average corridor width [m], sparse to dense
  /// Tree densities [trees/m^2], sparse to dense; when given they replace `corridors`: the
  /// forests are then drawn at these densities and the sweep's axis is the density.
  std::vector<double> tree_densities;
  double length = 50, width = 20;
  std::vector<int> baseline_levels{1, 2};
  int densities = 0;  ///< use only the first N densities (0: all)
  std::vector<std::string> slower_families;  ///< lattices of an extra "adaptive-families" planner
  std::vector<std::string> planners;         ///< run only these (names as in runs.csv); empty: all
  MissionSetup mission;
  DensitySweepParams() { mission.max_time = 60; }
};
/// The forest of one density-sweep run: `target` is a corridor width [m], or a density
/// [trees/m^2] when `p.tree_densities` is set.
ForestConfig density_sweep_world(const DensitySweepParams& p, double target, std::uint64_t seed);
int run_density_sweep(const SuiteOptions& o, const DensitySweepParams& p);

}  // namespace canopy::cli::bench
