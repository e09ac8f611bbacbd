// `canopy fly`: a closed-loop mission through a forest with the adaptive planner (or a fixed
// lattice member, or the input-sampling baseline), writing log.csv, trajectory.csv,
// summary.json and figures into OUT_DIR. The mission itself is canopy::run_fly
// (experiments/runs.hpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "canopy/core/error.hpp"
#include "canopy/experiments/runs.hpp"
#include "canopy/map/world.hpp"
#include "canopy/sim/simulator.hpp"
#include "cli_lattices.hpp"
#include "command.hpp"
#include "plot.hpp"

namespace canopy::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct FlyArgs {
  std::string world;
  std::string mission;
  std::string planner;
  std::vector<std::string> lattices;
  std::size_t vertices = 0;
  std::uint64_t seed = 1;
  double budget_ms = 0;
  std::string timing;
  std::string out;
  bool no_plots = false;
  bool quiet = false;
};

json plot_data(const World& w, const SimResult& r, const std::string& figure) {
  json j;
  j["figure"] = figure;
  j["lower"] = std::vector<double>(w.lower.data(), w.lower.data() + w.lower.size());
  j["upper"] = std::vector<double>(w.upper.data(), w.upper.data() + w.upper.size());
  json trees = json::array();
  for (const auto& t : w.trees) trees.push_back({t.x, t.y, t.radius});
  j["trees"] = trees;
  json boxes = json::array();
  for (const auto& b : w.boxes) boxes.push_back({b.lower[0], b.lower[1], b.upper[0], b.upper[1]});
  j["boxes"] = boxes;
  j["start"] = {r.start[0], r.start[1]};
  j["goal"] = {r.goal[0], r.goal[1]};
  j["outcome"] = to_string(r.outcome);
  j["planner"] = r.planner;
  json tx = json::array(), ty = json::array(), tt = json::array(), sp = json::array();
  for (const auto& s : r.trajectory) {
    if (s.t > r.mission_time + 1e-9) break;
    tt.push_back(s.t);
    tx.push_back(s.state(0, 0));
    ty.push_back(s.state(0, 1));
    sp.push_back(VecX(s.state.vel()).norm());
  }
  j["traj"] = {{"t", tt}, {"x", tx}, {"y", ty}, {"speed", sp}};
  json lt = json::array(), pm = json::array(), bm = json::array(), dp = json::array(), dg = json::array(),
       ok = json::array(), vm = json::array();
  for (const auto& row : r.log) {
    lt.push_back(row.record.time);
    pm.push_back(row.record.planning_ms);
    bm.push_back(row.record.budget_ms);
    dp.push_back(std::isfinite(row.dispersion) ? json(row.dispersion) : json(nullptr));
    dg.push_back(row.distance_to_goal);
    ok.push_back(row.record.planned ? (row.record.committed ? 1 : 0) : -1);
    vm.push_back(std::isfinite(row.record.vmax) ? json(row.record.vmax) : json(nullptr));
  }
  j["log"] = {{"time", lt}, {"planning_ms", pm}, {"budget_ms", bm}, {"dispersion", dp}, {"distance", dg},
              {"committed", ok}, {"vmax", vm}};
  return j;
}

void run_fly(const FlyArgs& a) {
  if (a.out.empty()) throw InvalidArgument("fly: -o OUT_DIR is required");
  FlyJob job;
  job.world_path = a.world;
  job.seed = a.seed;
  job.mission_path = a.mission;
  if (!a.planner.empty()) job.planner = parse_planner_kind(a.planner);
  job.lattices = a.lattices;
  job.vertices = a.vertices;
  job.budget_ms = a.budget_ms;
  if (!a.timing.empty()) job.timing = parse_timing_mode(a.timing);
  LatticeProvider lattices = cli_lattice_provider(a.quiet);
  const FlyOutput fly = canopy::run_fly(job, lattices);
  const SimResult& r = fly.result;

  fs::create_directories(a.out);
  const fs::path out(a.out);
  write_log_csv(r, (out / "log.csv").string());
  write_trajectory_csv(r, (out / "trajectory.csv").string());
  std::ofstream(out / "summary.json") << fly.summary().dump(2) << '\n';
  write_world(fly.world, (out / "world.yaml").string());
  if (!a.no_plots && fly.world.dim == 2) {
    make_figure("fly", plot_data(fly.world, r, "top"), out / "top_view.png");
    make_figure("fly", plot_data(fly.world, r, "timing"), out / "planning_time.png");
    make_figure("fly", plot_data(fly.world, r, "distance"), out / "distance_to_goal.png");
  }
  if (!a.quiet)
    std::printf("%s: %s in %.2f s, path %.1f m, mean %.2f m/s, max %.2f m/s, %llu replans, %llu timeouts, "
                "%llu failures, %llu dispersion switches, %llu family switches -> %s\n",
                r.planner.c_str(), to_string(r.outcome), r.mission_time, r.path_length, r.mean_speed, r.max_speed,
                static_cast<unsigned long long>(r.replans), static_cast<unsigned long long>(r.timeouts),
                static_cast<unsigned long long>(r.failures), static_cast<unsigned long long>(r.dispersion_switches),
                static_cast<unsigned long long>(r.family_switches), a.out.c_str());
  exit_code() = r.outcome == MissionOutcome::success ? kExitOk : kExitFailed;
}

const Registration reg("fly", [](CLI::App& app) {
  auto args = std::make_shared<FlyArgs>();
  auto* cmd = app.add_subcommand("fly", "fly a simulated mission through a forest (closed loop, range sensor, replanning)");
  cmd->add_option("world", args->world, "canopy world file (default: a sparse-to-dense forest from --seed)");
  cmd->add_option("--mission", args->mission, "mission file (default: data/missions/default.yaml)");
  cmd->add_option("--planner", args->planner, "adaptive | lattice | input-sampling (default: the mission's)")
      ->check(CLI::IsMember({"adaptive", "lattice", "input-sampling"}));
  cmd->add_option("--lattice", args->lattices,
                  "lattice file or build config (built once and cached); repeat for more families");
  cmd->add_option("--vertices", args->vertices, "lattice planner: family member with this many vertices");
  cmd->add_option("--seed", args->seed, "seed of the default forest");
  cmd->add_option("--budget-ms", args->budget_ms, "planning budget per replan [ms]")->check(CLI::PositiveNumber);
  cmd->add_option("--timing", args->timing, "work (deterministic: collision checks x cost per check) | wall")
      ->check(CLI::IsMember({"work", "wall"}));
  cmd->add_option("-o,--out", args->out, "output directory")->required();
  cmd->add_flag("--no-plots", args->no_plots, "skip the PNG figures");
  cmd->add_flag("-q,--quiet", args->quiet, "no summary line");
  cmd->callback([args] { run_fly(*args); });
});

}  // namespace
}  // namespace canopy::cli
