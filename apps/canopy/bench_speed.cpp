// `canopy bench speed`: the micro-benchmarks run together and written as one table — BVP
// solves, a small lattice build, single plans on the authors' forest map (or a generated
// forest when it is absent) and the steps of a replanning loop. Wall-clock times are the
// measure here; they are machine-dependent and never asserted on.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <random>

#include "bench_common.hpp"
#include "bench_mission.hpp"
#include "bench_suites.hpp"
#include "canopy/adaptive/adaptive_planner.hpp"
#include "canopy/bvp/bvp.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/map/generators.hpp"
#include "canopy/map/io.hpp"
#include "canopy/mission/mission.hpp"
#include "canopy/search/collision.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/sim/sensor.hpp"
#include "command.hpp"

namespace canopy::cli::bench {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }


struct Sample {
  Sample(std::string b, int r, bool s, double v, std::string u, std::uint64_t e = 0, std::uint64_t c = 0,
         double k = std::nan(""))
      : bench(std::move(b)), repeat(r), success(s), value(v), unit(std::move(u)), expansions(e), collision_checks(c),
        cost(k) {}
  std::string bench;
  int repeat = 0;
  bool success = true;
  double value = 0;
  std::string unit;
  std::uint64_t expansions = 0, collision_checks = 0;
  double cost = std::nan("");
};

struct Row {
  Row() = default;
  Row(std::string b, std::string u, std::string n) : bench(std::move(b)), unit(std::move(u)), note(std::move(n)) {}
  std::string bench, unit, note;
  std::vector<double> values;
  int successes = 0, total = 0;
  double checks = std::nan(""), expansions = std::nan("");
};

}  // namespace

int run_speed(const SuiteOptions& o, const SpeedParams& p) {
  const auto guard = limit_threads(o.threads);
  const int scale = o.runs > 0 ? o.runs : 0;
  std::vector<Sample> samples;
  std::vector<Row> rows;
  auto add_row = [&](const std::string& bench, const std::string& unit, const std::string& note) {
    Row r(bench, unit, note);
    std::vector<double> ex, ck;
    for (const auto& s : samples) {
      if (s.bench != bench) continue;
      ++r.total;
      r.successes += s.success;
      r.values.push_back(s.value);
      ex.push_back(static_cast<double>(s.expansions));
      ck.push_back(static_cast<double>(s.collision_checks));
    }
    if (!ck.empty() && summarize(ck).max > 0) {
      r.checks = summarize(ck).median;
      r.expansions = summarize(ex).median;
    }
    rows.push_back(r);
  };

  const std::string lattice_path = o.lattice.empty() ? "data/lattices/fig2.yaml" : o.lattice;
  const Lattice lat = load_lattice_or_build(lattice_path, o.quiet);
  const Dynamics dyn = lat.params.dynamics;

  // 1. BVP solves between seeded random states within the lattice's limits.
  {
    const BvpSolver solver(dyn, lat.params.bvp_options());
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<State> from, to;
    for (int i = 0; i < 1024; ++i) {
      for (auto* v : {&from, &to}) {
        State s(dyn.dim, dyn.order);
        for (int a = 0; a < dyn.dim; ++a) {
          s(0, a) = lat.params.pmax * u(rng);
          s(1, a) = dyn.limits.vmax * u(rng);
          if (dyn.order == 3) s(2, a) = (std::isfinite(dyn.limits.amax) ? dyn.limits.amax : 3.0) * u(rng);
        }
        v->push_back(s);
      }
    }
    const int reps = scale ? scale : 20;
    std::size_t feasible = 0;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = Clock::now();
      double sink = 0;
      for (std::size_t i = 0; i < from.size(); ++i) {
        const BvpResult res = solver.solve(from[i], to[i]);
        if (res.ok()) sink += res.cost, ++feasible;
      }
      const double us = ms_since(t0) * 1000.0 / static_cast<double>(from.size());
      samples.emplace_back("bvp.solve", r, std::isfinite(sink), us, "us/solve");
    }
    add_row("bvp.solve", "us/solve",
            fmt::format("{}D q={}, 1024 random pairs, {:.0f}% feasible", dyn.dim, dyn.order,
                        100.0 * static_cast<double>(feasible) / static_cast<double>(reps * from.size())));
  }

  // 2. A small lattice build (single-threaded for a stable number, then on every core).
  if (std::filesystem::exists(p.small_config)) {
    BuildConfig cfg = read_build_config(p.small_config);
    const int reps = scale ? std::min(scale, 5) : 3;
    for (int threads : {1, 0}) {
      const auto g = limit_threads(threads);
      const std::string name = threads == 1 ? "lattice.build (1 thread)" : "lattice.build (all threads)";
      for (int r = 0; r < reps; ++r) {
        const auto t0 = Clock::now();
        const Lattice small = build_lattice(cfg);
        samples.emplace_back(name, r, !small.vertices.empty(), ms_since(t0), "ms");
      }
      add_row(name, "ms",
              fmt::format("{}: {} vertices, {} samples", std::filesystem::path(p.small_config).filename().string(),
                          cfg.max_vertices, cfg.params.samples));
    }
  } else {
    rows.emplace_back("lattice.build", "ms", fmt::format("skipped: {} not found", p.small_config));
  }

  // 3. Single plans on the authors' forest map (generated forest when absent).
  {
    const std::string ref = p.reference_dir.empty() ? "" : p.reference_dir + "/trees_dispersion_0.6.yaml";
    OccupancyGrid raw;
    VecX start = v2(2, 5), goal = v2(78, 5);
    std::string map_note;
    if (!ref.empty() && std::filesystem::exists(ref)) {
      MapData md = load_map(ref);
      raw = md.grid;
      if (md.start) start = *md.start;
      if (md.goal) goal = *md.goal;
      map_note = "authors' trees_dispersion_0.6.yaml";
    } else {
      ForestConfig fc;
      fc.lower = v2(0, 0);
      fc.upper = v2(80, 10);
      fc.seed = o.seed;
      fc.density = {DensitySpec::Kind::trees_per_m2, 30.0 / 800.0};
      fc.start = start;
      fc.goal = goal;
      raw = rasterize(generate_forest(fc), 0.05);
      map_note = "generated forest 80x10 m, 30 trees (trees_dispersion_0.6.yaml absent)";
      rows.emplace_back("note", "", "authors' map absent: plans run on a generated forest");
    }
    const double radius = 0.3;
    const OccupancyGrid map = planning_map(raw, radius);
    const ClearanceField field(map);
    PlanRequest req;
    req.map = &map;
    req.clearance = &field;
    req.start = State::at_rest(start, dyn.order);
    req.goal.position = goal;
    req.goal.tolerance = 1.0;
    req.budget.work_units = 50e6;
    const int reps = scale ? scale : 3;
    std::vector<std::size_t> members(lat.family.begin(), lat.family.end());
    if (members.empty()) members.push_back(lat.default_member());
    for (auto k : members) {
      LatticePlanner planner(lat.graph(k));
      const std::string name = fmt::format("plan.lattice-{}", k);
      std::string status;
      for (int r = 0; r < reps; ++r) {
        const PlanResult res = planner.plan(req);
        status = to_string(res.status);
        if (res.solved()) status += fmt::format(", cost {:.1f}", res.cost);
        samples.emplace_back(name, r, res.solved(), res.stats.time_ms, "ms", res.stats.expansions,
                             res.stats.collision_checks, res.cost);
      }
      add_row(name, "ms", fmt::format("{}; dispersion {:.4g}; {}", map_note, lat.dispersion(k), status));
    }
    const InputSamplingOptions io = baseline_options(lat, 1, 2.0);
    InputSamplingPlanner base(io);
    std::string status;
    for (int r = 0; r < reps; ++r) {
      const PlanResult res = base.plan(req);
      status = to_string(res.status);
      if (res.solved()) status += fmt::format(", cost {:.1f}", res.cost);
      samples.emplace_back("plan.input-sampling", r, res.solved(), res.stats.time_ms, "ms", res.stats.expansions,
                           res.stats.collision_checks, res.cost);
    }
    add_row("plan.input-sampling", "ms",
            fmt::format("{}; {} inputs, dt {} s, u_max {}; {}", map_note, base.num_inputs(), io.dt, io.u_max, status));
  }

  // 4. Replanning steps: sensor update + one cycle of the replanning loop with the adaptive
  //    planner in a generated forest (work-budgeted, so every repeat does the same work).
  {
    ForestConfig fc;
    fc.lower = v2(0, 0);
    fc.upper = v2(60, 20);
    fc.seed = o.seed;
    fc.density = {DensitySpec::Kind::corridor_width, 3.0};
    fc.start = v2(2, 10);
    fc.goal = v2(58, 10);
    const World world = generate_forest(fc);
    const OccupancyGrid truth = rasterize(world, 0.1);
    const int cycles = 40;
    const int reps = scale ? std::min(scale, 5) : 2;
    for (int r = 0; r < reps; ++r) {
      AdaptivePlannerOptions ao;
      AdaptivePlanner planner = AdaptivePlanner::from_lattices({{"fig2", &lat}}, ao);
      MissionConfig mc;
      ReplanLoop loop(planner, mc, *fc.start, *fc.goal);
      OccupancyGrid known(2, truth.origin(), truth.resolution(), truth.size(), Cell::unknown);
      const RangeSensor sensor;
      for (int c = 0; c < cycles; ++c) {
        const auto t0 = Clock::now();
        sensor.update(truth, known, loop.state_at(loop.now()).pos());
        const ReplanRecord rec = loop.replan(known);
        samples.emplace_back("replan.step", r * cycles + c, rec.status == PlanStatus::solved, ms_since(t0), "ms",
                             rec.expansions, rec.collision_checks);
        if ((loop.state_at(loop.now()).pos() - *fc.goal).norm() < 1.0) break;
      }
    }
    add_row("replan.step", "ms", "sensor update + one replan cycle (adaptive, 60x20 m forest, corridor 3 m)");
  }

  Csv csv({"planner", "seed", "success", "value", "unit", "expansions", "collision_checks", "cost"});
  for (const auto& s : samples)
    csv.add({s.bench, std::to_string(s.repeat), boolean(s.success), num(s.value), s.unit, std::to_string(s.expansions),
             std::to_string(s.collision_checks), s.success ? num(s.cost) : ""});
  csv.write(o.out_dir / "runs.csv");

  Table table({"benchmark", "runs", "solved", "median", "min", "p90", "unit", "collision checks", "expansions", "note"});
  json jrows = json::array();
  for (const auto& r : rows) {
    const Summary s = summarize(r.values);
    std::vector<double> sorted = r.values;
    std::sort(sorted.begin(), sorted.end());
    const double p90 = quantile_sorted(sorted, 0.9);
    table.add({r.bench, std::to_string(r.total), r.total ? fmt::format("{}/{}", r.successes, r.total) : "-",
               s.n ? fmt::format("{:.4g}", s.median) : "-", s.n ? fmt::format("{:.4g}", s.min) : "-",
               s.n ? fmt::format("{:.4g}", p90) : "-", r.unit, std::isnan(r.checks) ? "" : fmt::format("{:.4g}", r.checks),
               std::isnan(r.expansions) ? "" : fmt::format("{:.4g}", r.expansions), r.note});
    jrows.push_back({{"benchmark", r.bench},
                     {"runs", r.total},
                     {"solved", r.successes},
                     {"median", jnum(s.median)},
                     {"min", jnum(s.min)},
                     {"p90", jnum(p90)},
                     {"unit", r.unit},
                     {"note", r.note}});
  }
  {
    std::ofstream out(o.out_dir / "summary.json");
    out << json{{"suite", "speed"}, {"lattice", lattice_path}, {"rows", jrows}}.dump(2) << "\n";
  }
  write_and_print(o.out_dir / "table.md",
                  "speed: wall-clock medians (machine-dependent; compare ratios, not absolute numbers)\n" +
                      table.markdown());
  return kExitOk;
}

}  // namespace canopy::cli::bench
