// `canopy bench dispersion-sweep`: the paper's Figure 2. Every member of one family plans
// from (5, 10) at rest to (55, 50) on the same seeded random obstacle maps; per dispersion:
// success rate, cost and duration over the successful runs only, expansions, collision
// checks (point queries) and planning time.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <memory>
#include <mutex>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "bench_common.hpp"
#include "bench_suites.hpp"
#include "command.hpp"
#include "canopy/map/generators.hpp"
#include "canopy/map/world.hpp"
#include "canopy/search/collision.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/search/verify.hpp"

namespace canopy::cli::bench {

namespace {

using nlohmann::json;

struct Run {
  PlanStatus status = PlanStatus::invalid_request;
  double cost = kInf, duration = kInf, path_length = kInf;
  PlanStats stats;
  bool verified = false;
  std::string verify_findings;
  std::vector<std::array<double, 2>> path;  ///< kept for the example map only
};

double path_length(const Trajectory& t) {
  const double T = t.duration();
  const int n = std::max(2, static_cast<int>(T / 0.01));
  double len = 0;
  VecX prev = t.eval(0, 0);
  for (int i = 1; i <= n; ++i) {
    const VecX p = t.eval(0, T * i / n);
    len += (p - prev).norm();
    prev = p;
  }
  return len;
}

}  // namespace

ObstacleFieldConfig dispersion_sweep_field(const DispersionSweepParams& p, std::uint64_t seed) {
  ObstacleFieldConfig c;
  c.dim = 2;
  c.lower = v2(0, 0);
  c.upper = v2(p.world_size, p.world_size);
  c.seed = seed;
  c.shape = p.cylinders ? ObstacleShape::cylinders : ObstacleShape::boxes;
  c.count = p.obstacles;
  c.size_min = p.size_min;
  c.size_max = p.size_max;
  c.min_spacing = p.spacing;
  c.start = v2(p.start[0], p.start[1]);
  c.goal = v2(p.goal[0], p.goal[1]);
  c.clear_radius = p.clear_radius;
  return c;
}

int run_dispersion_sweep(const SuiteOptions& o, const DispersionSweepParams& p) {
  const std::string lattice_path = o.lattice.empty() ? p.default_lattice : o.lattice;
  const Lattice lat = load_lattice_or_build(lattice_path, o.quiet);
  if (lat.params.dynamics.dim != 2)
    throw FormatError(lattice_path, "dim", "dispersion-sweep needs a 2D lattice");
  std::vector<std::size_t> members(lat.family.begin(), lat.family.end());
  if (members.empty()) members.push_back(lat.default_member());
  std::vector<LatticeGraphPtr> graphs;
  for (auto k : members) graphs.push_back(lat.graph(k));
  const std::size_t nm = graphs.size();
  const int maps = o.runs > 0 ? o.runs : 100;
  const auto guard = limit_threads(o.threads);

  LatticePlannerOptions po;
  po.lazy = p.lazy;
  const Dynamics dyn = lat.params.dynamics;

  std::vector<std::vector<Run>> runs(static_cast<std::size_t>(maps), std::vector<Run>(nm));
  std::vector<int> obstacle_counts(static_cast<std::size_t>(maps), 0);
  std::vector<World> example;  // map 0, for the figure
  std::mutex example_mutex;
  tbb::enumerable_thread_specific<std::vector<std::unique_ptr<LatticePlanner>>> planners([&] {
    std::vector<std::unique_ptr<LatticePlanner>> v;
    for (const auto& g : graphs) v.push_back(std::make_unique<LatticePlanner>(g, po));
    return v;
  });
  std::atomic<std::size_t> done{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, maps, 1), [&](const tbb::blocked_range<int>& range) {
    auto& mine = planners.local();
    for (int m = range.begin(); m != range.end(); ++m) {
      const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(m);
      const World world = generate_obstacle_field(dispersion_sweep_field(p, seed));
      obstacle_counts[static_cast<std::size_t>(m)] = static_cast<int>(world.boxes.size() + world.trees.size());
      if (m == 0) {
        std::lock_guard lock(example_mutex);
        example.push_back(world);
      }
      const OccupancyGrid raw = rasterize(world, p.resolution);
      const OccupancyGrid map = planning_map(raw, p.robot_radius, po.collision);
      const ClearanceField field(map);
      for (std::size_t k = 0; k < nm; ++k) {
        PlanRequest req;
        req.map = &map;
        req.clearance = &field;
        req.start = State::at_rest(v2(p.start[0], p.start[1]), dyn.order);
        req.goal.position = v2(p.goal[0], p.goal[1]);
        req.goal.tolerance = p.goal_tolerance;
        req.budget.work_units = static_cast<double>(p.work_budget);
        const PlanResult res = mine[k]->plan(req);
        Run& r = runs[static_cast<std::size_t>(m)][k];
        r.status = res.status;
        r.stats = res.stats;
        if (res.solved()) {
          r.cost = res.cost;
          r.duration = res.trajectory.duration();
          r.path_length = path_length(res.trajectory);
          VerifyOptions vo;
          vo.robot_radius = p.robot_radius;
          vo.order = dyn.order;
          vo.limits = dyn.limits;
          vo.goal = req.goal.position;
          vo.goal_tolerance = p.goal_tolerance;
          vo.start = req.start.pos();
          const VerifyReport rep = verify_plan(res.trajectory, raw, vo);
          r.verified = rep.ok;
          for (const auto& f : rep.findings) r.verify_findings += (r.verify_findings.empty() ? "" : "; ") + f;
          if (m == 0) {
            const double T = r.duration;
            const int n = std::max(2, static_cast<int>(T / 0.05));
            for (int i = 0; i <= n; ++i) {
              const VecX q = res.trajectory.eval(0, T * i / n);
              r.path.push_back({q[0], q[1]});
            }
          }
        }
      }
      const std::size_t d = ++done;
      if (d % std::max<std::size_t>(1, static_cast<std::size_t>(maps) / 10) == 0 || d == static_cast<std::size_t>(maps))
        progress(o, "dispersion-sweep", d, static_cast<std::size_t>(maps));
    }
  });

  // runs.csv
  Csv csv({"planner", "member", "vertices", "dispersion", "edges", "seed", "obstacles", "success", "status", "cost",
           "duration", "path_length", "expansions", "generated", "collision_checks", "online_bvps", "time_ms",
           "verified"});
  std::size_t unverified = 0;
  for (int m = 0; m < maps; ++m) {
    for (std::size_t k = 0; k < nm; ++k) {
      const Run& r = runs[static_cast<std::size_t>(m)][k];
      const bool ok = r.status == PlanStatus::solved;
      if (ok && !r.verified) {
        ++unverified;
        std::fprintf(stderr, "dispersion-sweep: map seed %llu, %zu vertices: plan FAILED the independent check: %s\n",
                     static_cast<unsigned long long>(o.seed + static_cast<std::uint64_t>(m)), members[k],
                     r.verify_findings.c_str());
      }
      csv.add({fmt::format("lattice-{}", members[k]), std::to_string(k), std::to_string(members[k]),
               num(graphs[k]->dispersion()), std::to_string(graphs[k]->num_edges()),
               std::to_string(o.seed + static_cast<std::uint64_t>(m)),
               std::to_string(obstacle_counts[static_cast<std::size_t>(m)]), boolean(ok), to_string(r.status),
               ok ? num(r.cost) : "", ok ? num(r.duration) : "", ok ? num(r.path_length) : "",
               std::to_string(r.stats.expansions), std::to_string(r.stats.generated),
               std::to_string(r.stats.collision_checks), std::to_string(r.stats.online_bvps), num(r.stats.time_ms),
               ok ? boolean(r.verified) : ""});
    }
  }
  csv.write(o.out_dir / "runs.csv");

  // Maps solved by every member: the paired cost comparison (successful-only means are
  // biased when sparse members fail on the harder maps).
  std::vector<int> common;
  for (int m = 0; m < maps; ++m) {
    bool all = true;
    for (std::size_t k = 0; k < nm; ++k) all = all && runs[static_cast<std::size_t>(m)][k].status == PlanStatus::solved;
    if (all) common.push_back(m);
  }

  Table table({"vertices", "dispersion", "edges", "success", "cost (solved)", "duration s (solved)",
               "cost / densest (common)", "expansions (median)", "collision checks (median)", "time ms (median)"});
  json summary;
  summary["suite"] = "dispersion-sweep";
  summary["maps"] = maps;
  summary["common_maps"] = common.size();
  summary["lattice"] = lattice_path;
  summary["setup"] = {{"world", {0, 0, p.world_size, p.world_size}},
                      {"start", {p.start[0], p.start[1]}},
                      {"goal", {p.goal[0], p.goal[1]}},
                      {"goal_tolerance", p.goal_tolerance},
                      {"obstacles", p.obstacles},
                      {"shape", p.cylinders ? "cylinders" : "boxes"},
                      {"size", {p.size_min, p.size_max}},
                      {"spacing", p.spacing},
                      {"clear_radius", p.clear_radius},
                      {"resolution", p.resolution},
                      {"robot_radius", p.robot_radius},
                      {"work_budget", p.work_budget},
                      {"lazy", p.lazy},
                      {"vmax", dyn.limits.vmax},
                      {"amax", dyn.limits.amax},
                      {"jmax", jnum(dyn.limits.jmax)},
                      {"rho", lat.params.rho},
                      {"order", dyn.order}};
  json rows = json::array();
  for (std::size_t k = 0; k < nm; ++k) {
    std::vector<double> cost, dur, exp, checks, time, ratio;
    int solved = 0;
    for (int m = 0; m < maps; ++m) {
      const Run& r = runs[static_cast<std::size_t>(m)][k];
      exp.push_back(static_cast<double>(r.stats.expansions));
      checks.push_back(static_cast<double>(r.stats.collision_checks));
      time.push_back(r.stats.time_ms);
      if (r.status != PlanStatus::solved) continue;
      ++solved;
      cost.push_back(r.cost);
      dur.push_back(r.duration);
    }
    for (int m : common)
      ratio.push_back(runs[static_cast<std::size_t>(m)][k].cost / runs[static_cast<std::size_t>(m)][nm - 1].cost);
    const Summary sc = summarize(cost), sd = summarize(dur), se = summarize(exp), sk = summarize(checks),
                  st = summarize(time), sr = summarize(ratio);
    const double rate = static_cast<double>(solved) / maps;
    table.add({std::to_string(members[k]), fmt::format("{:.4g}", graphs[k]->dispersion()),
               std::to_string(graphs[k]->num_edges()), fmt::format("{:.2f}", rate), mean_pm(sc, 1), mean_pm(sd, 2),
               sr.n ? fmt::format("{:.3f}", sr.mean) : "-", fmt::format("{:.0f}", se.median),
               fmt::format("{:.3g}", sk.median), fmt::format("{:.1f}", st.median)});
    auto sj = [](const Summary& s) {
      return json{{"n", s.n},           {"mean", jnum(s.mean)}, {"std", jnum(s.stddev)}, {"median", jnum(s.median)},
                  {"q25", jnum(s.q25)}, {"q75", jnum(s.q75)},   {"min", jnum(s.min)},    {"max", jnum(s.max)}};
    };
    rows.push_back({{"vertices", members[k]},
                    {"dispersion", graphs[k]->dispersion()},
                    {"edges", graphs[k]->num_edges()},
                    {"success_rate", rate},
                    {"cost", sj(sc)},
                    {"duration", sj(sd)},
                    {"cost_ratio_common", sj(sr)},
                    {"expansions", sj(se)},
                    {"collision_checks", sj(sk)},
                    {"time_ms", sj(st)}});
  }
  summary["members"] = rows;
  summary["unverified_plans"] = unverified;
  {
    std::ofstream out(o.out_dir / "summary.json");
    out << summary.dump(2) << "\n";
  }
  const std::string text =
      fmt::format("dispersion-sweep: {} maps ({} {} of {}-{} m, spacing {} m, in {} x {} m), {} solved by every member\n",
                  maps, p.obstacles, p.cylinders ? "cylinders" : "boxes", p.size_min, p.size_max, p.spacing,
                  p.world_size, p.world_size, common.size()) +
      table.markdown() +
      (unverified ? fmt::format("WARNING: {} accepted plans failed the independent check\n", unverified) : "");
  write_and_print(o.out_dir / "table.md", text);

  // Figures: the sweep, and the example map with every member's path.
  figure(o, "bench_dispersion", summary, "dispersion_sweep");
  if (!example.empty()) {
    json ex;
    const World& w = example.front();
    ex["bounds"] = {w.lower[0], w.lower[1], w.upper[0], w.upper[1]};
    json boxes = json::array(), trees = json::array();
    for (const auto& b : w.boxes) boxes.push_back({b.lower[0], b.lower[1], b.upper[0], b.upper[1]});
    for (const auto& t : w.trees) trees.push_back({t.x, t.y, t.radius});
    ex["boxes"] = boxes;
    ex["trees"] = trees;
    ex["start"] = {p.start[0], p.start[1]};
    ex["goal"] = {p.goal[0], p.goal[1]};
    ex["goal_tolerance"] = p.goal_tolerance;
    ex["seed"] = o.seed;
    json paths = json::array();
    for (std::size_t k = 0; k < nm; ++k) {
      const Run& r = runs[0][k];
      paths.push_back({{"vertices", members[k]},
                       {"dispersion", graphs[k]->dispersion()},
                       {"status", to_string(r.status)},
                       {"cost", jnum(r.cost)},
                       {"duration", jnum(r.duration)},
                       {"collision_checks", r.stats.collision_checks},
                       {"path", r.path}});
    }
    ex["paths"] = paths;
    figure(o, "bench_dispersion_map", ex, "dispersion_sweep_map");
  }
  return unverified ? kExitFailed : kExitOk;
}

}  // namespace canopy::cli::bench
