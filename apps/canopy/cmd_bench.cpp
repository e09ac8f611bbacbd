// `canopy bench SUITE [--seeds N | --maps N] -o DIR`: the experiment suites
// (bench_*.cpp). Each writes DIR/runs.csv (one row per run: planner, seed, success and the
// suite's measures), DIR/summary.json, DIR/table.md (printed) and PNG figures.
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "bench_common.hpp"
#include "bench_suites.hpp"
#include "canopy/core/error.hpp"
#include "command.hpp"

namespace canopy::cli {
namespace {

using bench::SuiteOptions;

void prepare(SuiteOptions& o) {
  if (o.out_dir.empty()) throw InvalidArgument("bench: -o DIR is required");
  if (o.runs < 0) throw InvalidArgument(fmt::format("bench: --seeds/--maps must be positive, got {}", o.runs));
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec || !std::filesystem::is_directory(o.out_dir))
    throw InvalidArgument(fmt::format("bench: cannot create the output directory {}", o.out_dir.string()));
}

/// Options every suite takes; `runs_name` is --maps or --seeds.
CLI::App* common(CLI::App* c, SuiteOptions& o, const std::string& runs_name, const std::string& runs_help) {
  c->add_option("-o,--output", o.out_dir, "output directory (created)")->required();
  c->add_option(runs_name, o.runs, runs_help);
  c->add_option("--first-seed", o.seed, "seed of the first run; run i uses first-seed + i")->capture_default_str();
  c->add_option("--threads", o.threads, "worker threads (0: all cores)")->capture_default_str();
  c->add_flag("--no-figures", [&o](std::int64_t) { o.figures = false; }, "skip the PNG figures");
  c->add_flag("--quiet", o.quiet, "no progress on stderr");
  return c;
}

void mission_options(CLI::App* c, bench::MissionSetup& m) {
  c->add_option("--max-time", m.max_time, "mission time limit [s]")->capture_default_str();
  c->add_option("--replan-period", m.replan_period, "replan period = planning latency [s]")->capture_default_str();
  c->add_option("--budget-ms", m.budget_ms, "planning budget per replan [ms]")->capture_default_str();
  c->add_option("--ms-per-check", m.ms_per_check, "work timing: stated cost of one collision check [ms]")
      ->capture_default_str();
  c->add_option("--horizon", m.horizon, "local window side [m]")->capture_default_str();
  c->add_option("--sensor-range", m.sensor_range, "sensor range [m]")->capture_default_str();
}

const Registration reg("bench", [](CLI::App& app) {
  auto* b = app.add_subcommand("bench", "experiment suites: dispersion-sweep, forest-mission, density-sweep, speed");
  b->require_subcommand(1);

  {
    auto o = std::make_shared<SuiteOptions>();
    auto p = std::make_shared<bench::DispersionSweepParams>();
    auto* c = common(b->add_subcommand("dispersion-sweep",
                                       "the paper's Figure 2: every family member on the same random obstacle maps"),
                     *o, "--maps", "number of maps (default 100)");
    c->add_option("--lattice", o->lattice, "build config (.yaml, built in memory) or lattice file")
        ->default_str(p->default_lattice);
    c->add_option("--obstacles", p->obstacles, "obstacles per map")->capture_default_str();
    c->add_option("--size-min", p->size_min, "smallest obstacle side [m]")->capture_default_str();
    c->add_option("--size-max", p->size_max, "largest obstacle side [m]")->capture_default_str();
    c->add_option("--spacing", p->spacing, "least gap between obstacles [m]")->capture_default_str();
    c->add_flag("--cylinders", p->cylinders, "cylinders (diameter = size) instead of boxes");
    c->add_option("--goal-tol", p->goal_tolerance, "goal radius [m]")->capture_default_str();
    c->add_option("--resolution", p->resolution, "map resolution [m]")->capture_default_str();
    c->add_option("--robot-radius", p->robot_radius, "robot radius [m]")->capture_default_str();
    c->add_option("--work-budget", p->work_budget, "collision checks per plan")->capture_default_str();
    c->add_flag("--lazy", p->lazy, "lazy collision checking");
    c->callback([o, p] {
      prepare(*o);
      exit_code() = bench::run_dispersion_sweep(*o, *p);
    });
  }
  {
    auto o = std::make_shared<SuiteOptions>();
    auto p = std::make_shared<bench::SpeedParams>();
    auto* c = common(b->add_subcommand("speed", "the micro-benchmarks (BVP, lattice build, single plans, replanning "
                                                "step) in one table"),
                     *o, "--seeds", "repetitions per benchmark (default: each benchmark's own)");
    c->add_option("--lattice", o->lattice, "lattice of the plan and replanning benchmarks (build config or file)")
        ->default_str("data/lattices/fig2.yaml");
    c->add_option("--reference-dir", p->reference_dir,
                  "directory with the authors' trees_dispersion_0.6.yaml (skipped with a note when absent)");
    c->add_option("--small-config", p->small_config, "config of the lattice-build benchmark")->capture_default_str();
    c->callback([o, p] {
      prepare(*o);
      exit_code() = bench::run_speed(*o, *p);
    });
  }
  {
    auto o = std::make_shared<SuiteOptions>();
    auto p = std::make_shared<bench::ForestMissionParams>();
    auto* c = common(b->add_subcommand("forest-mission", "the paper's Figure 5: sparse-to-dense forest missions, "
                                                         "adaptive planner against the input-sampling baseline"),
                     *o, "--seeds", "number of forests (default 20)");
    c->add_option("--lattice", o->lattice, "build config (.yaml) or lattice file")->default_str(p->default_lattice);
    c->add_option("--length", p->length, "forest length [m]")->capture_default_str();
    c->add_option("--width", p->width, "forest width [m]")->capture_default_str();
    c->add_option("--baseline-levels", p->baseline_levels, "input-sampling baselines: n (2n+1 inputs per axis)")
        ->capture_default_str();
    c->add_option("--slower-family", p->slower_families,
                  "lattice (file or build config) of a slower family; repeat for more. Adds the planner "
                  "adaptive-families: the main lattice's family, then these");
    c->add_option("--planners", p->planners,
                  "run only these planners (names as in runs.csv, e.g. adaptive input-sampling-3x3); default all");
    mission_options(c, p->mission);
    c->callback([o, p] {
      prepare(*o);
      exit_code() = bench::run_forest_mission(*o, *p);
    });
  }
  {
    auto o = std::make_shared<SuiteOptions>();
    auto p = std::make_shared<bench::DensitySweepParams>();
    auto* c = common(b->add_subcommand("density-sweep", "success rate and mean speed against forest density for "
                                                        "every planner"),
                     *o, "--seeds", "forests per density (default 20)");
    c->add_option("--lattice", o->lattice, "build config (.yaml) or lattice file")->default_str(p->default_lattice);
    c->add_option("--densities", p->densities, "use only the first N densities (sparse first)");
    auto* corridors = c->add_option("--corridors", p->corridors, "average corridor widths [m], sparse to dense");
    c->add_option("--trees-per-m2", p->tree_densities,
                  "tree densities [trees/m^2], sparse to dense (instead of --corridors)")
        ->excludes(corridors);
    c->add_option("--length", p->length, "forest length [m]")->capture_default_str();
    c->add_option("--baseline-levels", p->baseline_levels, "input-sampling baselines: n (2n+1 inputs per axis)")
        ->capture_default_str();
    c->add_option("--slower-family", p->slower_families,
                  "lattice (file or build config) of a slower family; repeat for more. Adds the planner "
                  "adaptive-families: the main lattice's family, then these");
    c->add_option("--planners", p->planners,
                  "run only these planners (names as in runs.csv, e.g. adaptive input-sampling-3x3); default all");
    mission_options(c, p->mission);
    c->callback([o, p] {
      prepare(*o);
      exit_code() = bench::run_density_sweep(*o, *p);
    });
  }
});

}  // namespace
}  // namespace canopy::cli
