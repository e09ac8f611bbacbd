// `canopy bench forest-mission`: the paper's Figure 5. Seeded sparse-to-dense forests
// (average corridor 8.13 m in the first half, 1.91 m in the second), flown by the adaptive
// planner and the uniform input-sampling baseline with the same speed limits, horizon,
// replan rate and (work) budget. Per planner: success rate, mission time, timeouts,
// distance to goal over time (median and spread across seeds) and dispersion over time.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "bench_common.hpp"
#include "bench_mission.hpp"
#include "bench_suites.hpp"
#include "command.hpp"

namespace canopy::cli::bench {

namespace {

using nlohmann::json;

json band(const std::vector<std::vector<double>>& series, std::size_t n) {
  json med = json::array(), lo = json::array(), hi = json::array();
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> col;
    for (const auto& s : series)
      if (i < s.size() && std::isfinite(s[i])) col.push_back(s[i]);
    std::sort(col.begin(), col.end());
    med.push_back(jnum(quantile_sorted(col, 0.5)));
    lo.push_back(jnum(quantile_sorted(col, 0.25)));
    hi.push_back(jnum(quantile_sorted(col, 0.75)));
  }
  return json{{"median", med}, {"q25", lo}, {"q75", hi}};
}

}  // namespace

ForestConfig forest_mission_world(const ForestMissionParams& p, std::uint64_t seed) {
  ForestConfig c;
  c.dim = 2;
  c.lower = v2(0, 0);
  c.upper = v2(p.length, p.width);
  c.seed = seed;
  c.regions = {{0, p.length / 2, {DensitySpec::Kind::corridor_width, p.sparse_corridor}},
               {p.length / 2, p.length, {DensitySpec::Kind::corridor_width, p.dense_corridor}}};
  c.start = v2(2, p.width / 2);
  c.goal = v2(p.length - 2, p.width / 2);
  c.clear_radius = 2.0;
  return c;
}

int run_forest_mission(const SuiteOptions& o, const ForestMissionParams& p) {
  const std::string lattice_path = o.lattice.empty() ? p.default_lattice : o.lattice;
  const Lattice lat = load_lattice_or_build(lattice_path, o.quiet);
  const int seeds = o.runs > 0 ? o.runs : 20;
  const auto guard = limit_threads(o.threads);
  const SlowerFamilies slower = load_slower_families(p.slower_families, lat, o.quiet);
  const std::vector<PlannerSpec> specs =
      select_planners(planner_specs(lat, false, p.baseline_levels, slower.refs()), p.planners);
  const std::size_t np = specs.size();

  std::vector<World> worlds(static_cast<std::size_t>(seeds));
  for (int s = 0; s < seeds; ++s)
    worlds[static_cast<std::size_t>(s)] = generate_forest(forest_mission_world(p, o.seed + static_cast<std::uint64_t>(s)));

  const std::size_t total = static_cast<std::size_t>(seeds) * np;
  std::vector<MissionRun> runs(total);
  std::atomic<std::size_t> done{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::size_t s = i / np, k = i % np;
      runs[i] = fly(worlds[s], specs[k], lat, p.mission, o.seed + s);
      const std::size_t d = ++done;
      if (d % std::max<std::size_t>(1, total / 10) == 0 || d == total) progress(o, "forest-mission", d, total);
    }
  });

  Csv csv({"planner", "seed", "success", "outcome", "mission_time", "path_length", "mean_speed", "max_speed",
           "min_clearance", "replans", "timeouts", "failures", "fallbacks", "dispersion_switches", "collision_checks",
           "planning_ms_total", "final_distance", "sparse_corridor", "dense_corridor", "trees", "message"});
  std::size_t collisions = 0, errors = 0;
  for (const auto& run : runs) {
    const SimResult& r = run.result;
    const auto& w = worlds[run.seed - o.seed];
    const bool ok = !run.error && r.outcome == MissionOutcome::success;
    collisions += !run.error && r.outcome == MissionOutcome::collision;
    errors += run.error;
    double final_distance = std::nan("");
    if (!r.trajectory.empty()) {
      const std::vector<double> g{r.mission_time};
      final_distance = distance_on_grid(r, g).front();
    }
    csv.add({run.planner, std::to_string(run.seed), boolean(ok), run.error ? "error" : to_string(r.outcome),
             ok ? num(r.mission_time) : "", num(r.path_length), num(r.mean_speed), num(r.max_speed),
             num(r.min_clearance), std::to_string(r.replans), std::to_string(r.timeouts), std::to_string(r.failures),
             std::to_string(r.fallbacks), std::to_string(r.dispersion_switches), std::to_string(r.collision_checks),
             num(r.planning_ms_total), num(final_distance),
             w.regions.size() > 0 ? num(w.regions[0].stats.corridor_width) : "",
             w.regions.size() > 1 ? num(w.regions[1].stats.corridor_width) : "", std::to_string(w.trees.size()),
             r.message});
  }
  csv.write(o.out_dir / "runs.csv");

  // Time series on a common grid.
  const double dt = 0.5;
  std::vector<double> grid;
  for (double t = 0; t <= p.mission.max_time + 1e-9; t += dt) grid.push_back(t);
  Table table({"planner", "success", "mission time s (solved)", "mean speed m/s", "timeouts / mission",
               "failures / mission", "fallbacks / mission", "dispersion switches", "outcomes"});
  json summary;
  summary["suite"] = "forest-mission";
  summary["seeds"] = seeds;
  summary["lattice"] = lattice_path;
  summary["slower_families"] = p.slower_families;
  summary["time"] = grid;
  summary["setup"] = {{"length", p.length},
                      {"width", p.width},
                      {"sparse_corridor", p.sparse_corridor},
                      {"dense_corridor", p.dense_corridor},
                      {"replan_period", p.mission.replan_period},
                      {"budget_ms", p.mission.budget_ms},
                      {"ms_per_check", p.mission.ms_per_check},
                      {"horizon", p.mission.horizon},
                      {"sensor_range", p.mission.sensor_range},
                      {"max_time", p.mission.max_time},
                      {"vmax", lat.params.dynamics.limits.vmax},
                      {"amax", lat.params.dynamics.limits.amax}};
  json planners = json::array();
  for (std::size_t k = 0; k < np; ++k) {
    std::vector<double> times, speeds, timeouts, failures, fallbacks, switches;
    std::vector<std::vector<double>> dist, disp;
    json disp_x = json::array();
    std::map<std::string, int> outcomes;
    int solved = 0;
    for (int s = 0; s < seeds; ++s) {
      const MissionRun& run = runs[static_cast<std::size_t>(s) * np + k];
      const SimResult& r = run.result;
      ++outcomes[run.error ? "error" : to_string(r.outcome)];
      if (run.error) continue;
      const bool ok = r.outcome == MissionOutcome::success;
      solved += ok;
      if (ok) times.push_back(r.mission_time);
      speeds.push_back(r.mean_speed);
      timeouts.push_back(static_cast<double>(r.timeouts));
      failures.push_back(static_cast<double>(r.failures));
      fallbacks.push_back(static_cast<double>(r.fallbacks));
      switches.push_back(static_cast<double>(r.dispersion_switches));
      dist.push_back(distance_on_grid(r, grid));
      disp.push_back(dispersion_on_grid(r, grid));
      json xs = json::array(), ds = json::array();
      for (const auto& row : r.log) {
        if (!std::isfinite(row.dispersion)) continue;
        xs.push_back(row.record.state.pos()[0]);
        ds.push_back(row.dispersion);
      }
      disp_x.push_back({{"seed", run.seed}, {"x", xs}, {"dispersion", ds}});
    }
    const Summary st = summarize(times), ss = summarize(speeds), sto = summarize(timeouts), sf = summarize(failures),
                  sfb = summarize(fallbacks), ssw = summarize(switches);
    std::string oc;
    for (const auto& [name, count] : outcomes) oc += (oc.empty() ? "" : ", ") + fmt::format("{} {}", name, count);
    const double rate = static_cast<double>(solved) / seeds;
    table.add({specs[k].name, fmt::format("{:.2f}", rate), mean_pm(st, 1), mean_pm(ss, 2), mean_pm(sto, 1),
               mean_pm(sf, 1), mean_pm(sfb, 1), mean_pm(ssw, 1), oc});
    planners.push_back({{"name", specs[k].name},
                        {"success_rate", rate},
                        {"mission_time", {{"mean", jnum(st.mean)}, {"std", jnum(st.stddev)}, {"median", jnum(st.median)}}},
                        {"mission_times", times},
                        {"timeouts_mean", jnum(sto.mean)},
                        {"outcomes", outcomes},
                        {"distance", band(dist, grid.size())},
                        {"dispersion", band(disp, grid.size())},
                        {"dispersion_vs_x", disp_x}});
  }
  summary["planners"] = planners;
  // Example forest (first seed) with every planner's flown path.
  {
    const World& w = worlds.front();
    json trees = json::array();
    for (const auto& t : w.trees) trees.push_back({t.x, t.y, t.radius});
    json paths = json::array();
    for (std::size_t k = 0; k < np; ++k) {
      const SimResult& r = runs[k].result;
      json xy = json::array();
      for (const auto& s : r.trajectory) {
        if (s.t > r.mission_time + 1e-9) break;
        xy.push_back({s.state.pos()[0], s.state.pos()[1], VecX(s.state.vel()).norm()});
      }
      paths.push_back({{"name", specs[k].name},
                       {"outcome", runs[k].error ? "error" : to_string(r.outcome)},
                       {"time", r.mission_time},
                       {"path", xy}});
    }
    summary["example"] = {{"seed", o.seed},
                          {"bounds", {w.lower[0], w.lower[1], w.upper[0], w.upper[1]}},
                          {"trees", trees},
                          {"start", {(*w.start)[0], (*w.start)[1]}},
                          {"goal", {(*w.goal)[0], (*w.goal)[1]}},
                          {"paths", paths}};
  }
  {
    std::ofstream out(o.out_dir / "summary.json");
    out << summary.dump(1) << "\n";
  }
  std::string text = fmt::format(
      "forest-mission: {} forests {}x{} m (corridor {} m then {} m), budget {} ms = {} checks per replan, period {} s\n",
      seeds, p.length, p.width, p.sparse_corridor, p.dense_corridor, p.mission.budget_ms,
      static_cast<std::uint64_t>(p.mission.budget_ms / p.mission.ms_per_check), p.mission.replan_period);
  text += table.markdown();
  if (collisions) text += fmt::format("WARNING: {} missions collided (a defect)\n", collisions);
  if (errors) text += fmt::format("WARNING: {} missions could not be simulated (see runs.csv message)\n", errors);
  write_and_print(o.out_dir / "table.md", text);
  figure(o, "bench_forest", summary, "forest_mission");
  return collisions || errors ? kExitFailed : kExitOk;
}

}  // namespace canopy::cli::bench
