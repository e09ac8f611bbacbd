// `canopy bench density-sweep`: beyond the paper. Success rate and mean speed against forest
// density (target average corridor width, sparse to dense) for the adaptive planner, every
// fixed member of its family and the input-sampling baseline at two input grids — where
// each planner breaks.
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

using nlohmann::json;

ForestConfig density_sweep_world(const DensitySweepParams& p, double target, std::uint64_t seed) {
  ForestConfig c;
  c.dim = 2;
  c.lower = v2(0, 0);
  c.upper = v2(p.length, p.width);
  c.seed = seed;
  c.density = {p.tree_densities.empty() ? DensitySpec::Kind::corridor_width : DensitySpec::Kind::trees_per_m2, target};
  c.start = v2(2, p.width / 2);
  c.goal = v2(p.length - 2, p.width / 2);
  c.clear_radius = 2.0;
  return c;
}

int run_density_sweep(const SuiteOptions& o, const DensitySweepParams& p) {
  // Bad densities are reported before the lattice is loaded or built (which can take minutes).
  // The sweep's axis: target corridor widths (sparse = wide first) or tree densities (sparse =
  // low first); `targets` holds whichever was asked for.
  const bool by_density = !p.tree_densities.empty();
  std::vector<double> targets = by_density ? p.tree_densities : p.corridors;
  if (p.densities > 0 && static_cast<std::size_t>(p.densities) < targets.size())
    targets.resize(static_cast<std::size_t>(p.densities));
  if (targets.empty()) throw InvalidArgument("density-sweep: no density given");
  for (double c : targets)
    if (!(c > 0) || !std::isfinite(c))
      throw InvalidArgument(fmt::format("density-sweep: {} must be positive and finite, got {}",
                                        by_density ? "tree densities" : "corridor widths", c));
  const std::string lattice_path = o.lattice.empty() ? p.default_lattice : o.lattice;
  const Lattice lat = load_lattice_or_build(lattice_path, o.quiet);
  const int seeds = o.runs > 0 ? o.runs : 20;
  const auto guard = limit_threads(o.threads);
  const SlowerFamilies slower = load_slower_families(p.slower_families, lat, o.quiet);
  const std::vector<PlannerSpec> specs =
      select_planners(planner_specs(lat, true, p.baseline_levels, slower.refs()), p.planners);
  const std::size_t np = specs.size(), nd = targets.size(), ns = static_cast<std::size_t>(seeds);

  std::vector<World> worlds(nd * ns);
  tbb::parallel_for(std::size_t{0}, nd * ns, [&](std::size_t i) {
    worlds[i] = generate_forest(density_sweep_world(p, targets[i / ns], o.seed + i % ns));
  });

  const std::size_t total = nd * ns * np;
  std::vector<MissionRun> runs(total);
  std::atomic<std::size_t> done{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::size_t w = i / np, k = i % np;
      runs[i] = fly(worlds[w], specs[k], lat, p.mission, o.seed + w % ns);
      runs[i].density_param = targets[w / ns];
      const std::size_t d = ++done;
      if (d % std::max<std::size_t>(1, total / 20) == 0 || d == total) progress(o, "density-sweep", d, total);
    }
  });

  Csv csv({"planner", "seed", "corridor_target", "density_target", "corridor_measured", "density", "success", "outcome", "mission_time",
           "mean_speed", "path_length", "replans", "timeouts", "failures", "fallbacks", "dispersion_switches",
           "collision_checks", "message"});
  std::size_t collisions = 0, errors = 0;
  for (std::size_t i = 0; i < total; ++i) {
    const MissionRun& run = runs[i];
    const World& w = worlds[i / np];
    const SimResult& r = run.result;
    const bool ok = !run.error && r.outcome == MissionOutcome::success;
    collisions += !run.error && r.outcome == MissionOutcome::collision;
    errors += run.error;
    const ForestStats fs = w.regions.empty() ? forest_stats(w) : w.regions.front().stats;
    csv.add({run.planner, std::to_string(run.seed), by_density ? "" : num(run.density_param),
             by_density ? num(run.density_param) : "", num(fs.corridor_width), num(fs.density),
             boolean(ok), run.error ? "error" : to_string(r.outcome), ok ? num(r.mission_time) : "",
             num(r.mean_speed), num(r.path_length), std::to_string(r.replans), std::to_string(r.timeouts),
             std::to_string(r.failures), std::to_string(r.fallbacks), std::to_string(r.dispersion_switches),
             std::to_string(r.collision_checks), r.message});
  }
  csv.write(o.out_dir / "runs.csv");

  json summary;
  summary["suite"] = "density-sweep";
  summary["seeds"] = seeds;
  summary["lattice"] = lattice_path;
  summary["slower_families"] = p.slower_families;
  summary["axis"] = by_density ? "trees_per_m2" : "corridor_width";
  summary["targets"] = targets;
  if (!by_density) summary["corridors"] = targets;
  summary["setup"] = {{"length", p.length},
                      {"width", p.width},
                      {"replan_period", p.mission.replan_period},
                      {"budget_ms", p.mission.budget_ms},
                      {"ms_per_check", p.mission.ms_per_check},
                      {"horizon", p.mission.horizon},
                      {"max_time", p.mission.max_time},
                      {"vmax", lat.params.dynamics.limits.vmax},
                      {"amax", lat.params.dynamics.limits.amax}};
  std::vector<double> measured_density(nd, 0), measured_corridor(nd, 0);
  for (std::size_t d = 0; d < nd; ++d) {
    double sum = 0, sum_c = 0;
    for (std::size_t s = 0; s < ns; ++s) {
      const World& w = worlds[d * ns + s];
      const ForestStats fs = w.regions.empty() ? forest_stats(w) : w.regions.front().stats;
      sum += fs.density;
      sum_c += fs.corridor_width;
    }
    measured_density[d] = sum / static_cast<double>(ns);
    measured_corridor[d] = sum_c / static_cast<double>(ns);
  }
  summary["density"] = measured_density;
  summary["corridor_measured"] = measured_corridor;

  std::vector<std::string> header{"planner"};
  for (double c : targets) header.push_back(by_density ? fmt::format("{}/m²", c) : fmt::format("{} m", c));
  Table success(header), speed(header);
  json planners = json::array();
  for (std::size_t k = 0; k < np; ++k) {
    std::vector<std::string> srow{specs[k].name}, vrow{specs[k].name};
    json rates = json::array(), speeds = json::array(), speeds_q25 = json::array(), speeds_q75 = json::array(),
         speeds_solved = json::array();
    for (std::size_t d = 0; d < nd; ++d) {
      int solved = 0;
      std::vector<double> v, vs;
      for (std::size_t s = 0; s < ns; ++s) {
        const MissionRun& run = runs[(d * ns + s) * np + k];
        if (run.error) continue;
        const bool ok = run.result.outcome == MissionOutcome::success;
        solved += ok;
        v.push_back(run.result.mean_speed);
        if (ok) vs.push_back(run.result.mean_speed);
      }
      const double rate = static_cast<double>(solved) / static_cast<double>(ns);
      const Summary sv = summarize(v), svs = summarize(vs);
      srow.push_back(fmt::format("{:.2f}", rate));
      vrow.push_back(svs.n ? fmt::format("{:.2f}", svs.median) : "-");
      rates.push_back(rate);
      speeds.push_back(jnum(sv.median));
      speeds_q25.push_back(jnum(sv.q25));
      speeds_q75.push_back(jnum(sv.q75));
      speeds_solved.push_back(jnum(svs.median));
    }
    success.add(srow);
    speed.add(vrow);
    json pj = {{"name", specs[k].name},
               {"kind", specs[k].kind == PlannerSpec::Kind::adaptive  ? "adaptive"
                        : specs[k].kind == PlannerSpec::Kind::lattice ? "lattice"
                                                                      : "baseline"},
               {"success_rate", rates},
               {"mean_speed_median", speeds},
               {"mean_speed_q25", speeds_q25},
               {"mean_speed_q75", speeds_q75},
               {"mean_speed_solved_median", speeds_solved}};
    if (specs[k].kind == PlannerSpec::Kind::lattice) pj["dispersion"] = lat.dispersion(specs[k].vertices);
    planners.push_back(pj);
  }
  summary["planners"] = planners;
  {
    std::ofstream out(o.out_dir / "summary.json");
    out << summary.dump(2) << "\n";
  }
  std::string text = fmt::format("density-sweep: {} forests per density, {}x{} m, budget {} ms = {} checks per replan\n",
                                 seeds, p.length, p.width, p.mission.budget_ms,
                                 static_cast<std::uint64_t>(p.mission.budget_ms / p.mission.ms_per_check));
  text += std::string(by_density ? "success rate by tree density [trees/m^2] (target):\n"
                                  : "success rate by average corridor width (target):\n") +
          success.markdown();
  text += "median mean speed of the successful missions [m/s]:\n" + speed.markdown();
  if (collisions) text += fmt::format("WARNING: {} missions collided (a defect)\n", collisions);
  if (errors) text += fmt::format("WARNING: {} missions could not be simulated (see runs.csv message)\n", errors);
  write_and_print(o.out_dir / "table.md", text);
  figure(o, "bench_density", summary, "density_sweep");
  return collisions || errors ? kExitFailed : kExitOk;
}

}  // namespace canopy::cli::bench
