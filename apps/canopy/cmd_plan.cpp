// `canopy plan` and `canopy verify`: one plan on a map with the lattice planner or the
// input-sampling baseline, written as PLAN.json (docs/formats.md), and its independent check.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "canopy/lattice/io.hpp"
#include "canopy/map/io.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/search/plan_io.hpp"
#include "canopy/search/verify.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "plot.hpp"

namespace canopy::cli {
namespace {

using nlohmann::json;

json vec_json(const VecX& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

/// Applies --unknown: "occupied", "free", or "auto" (occupied, unless the map has no free
/// cell at all, as in MPL files that mark all non-occupied space -1).
std::string apply_unknown_policy(OccupancyGrid& grid, const std::string& mode, const std::string& map_path) {
  if (mode == "occupied") {
    grid.policy().unknown_is_occupied = true;
  } else if (mode == "free") {
    grid.policy().unknown_is_occupied = false;
  } else if (mode == "auto") {
    const bool any_free = std::find(grid.cells().begin(), grid.cells().end(),
                                    static_cast<std::uint8_t>(Cell::free)) != grid.cells().end();
    grid.policy().unknown_is_occupied = any_free;
    if (!any_free && grid.unknown_fraction() > 0)
      std::fprintf(stderr, "canopy: note: %s has no free cell; its unknown cells are treated as free (--unknown)\n",
                   map_path.c_str());
  } else {
    throw InvalidArgument(fmt::format("--unknown must be auto, free or occupied, got '{}'", mode));
  }
  return grid.policy().unknown_is_occupied ? "occupied" : "free";
}

/// The raw map for figures: 2 = blocked, 1 = blocked only in the planning map (inflation), 0 = free.
json map_json(const OccupancyGrid& g, const OccupancyGrid& planning) {
  json cells = json::array();
  for (std::size_t i = 0; i < g.num_cells(); ++i) {
    const CellIndex c = g.unlinear(i);
    cells.push_back(g.blocked(c) ? 2 : planning.blocked(c) ? 1 : 0);
  }
  return {{"origin", vec_json(g.origin())},
          {"resolution", g.resolution()},
          {"size", {g.size()[0], g.size()[1], g.size()[2]}},
          {"blocked", cells}};
}

struct PlanOpts {
  std::string map, topic, lattice, planner = "lattice", start, goal, out, figure, unknown = "auto", heuristic = "min_time";
  std::size_t vertices = 0;
  double dispersion = 0;
  double goal_tol = 1.0, robot_radius = 0.3, budget_ms = 1000, epsilon = 1.0;
  std::uint64_t work_budget = 0;
  bool eager = false;
  bool lazy = false;
  bool dense_check = false;
  // baseline
  std::string control = "jerk";
  double u_max = 2.0, dt = 1.0;
  int levels = 1;
  double vmax = 0, amax = 0, jmax = 0, rho = 0;
};

int run_plan(const PlanOpts& o) {
  MapData md = load_map(o.map, {.topic = o.topic});
  const std::string unknown = apply_unknown_policy(md.grid, o.unknown, o.map);
  const int dim = md.grid.dim();

  std::unique_ptr<Planner> planner;
  LatticePlanner* lp = nullptr;
  InputSamplingPlanner* ip = nullptr;
  json extra;
  std::optional<Lattice> lattice;
  if (!o.lattice.empty()) {
    lattice = read_lattice(o.lattice);
    if (!lattice->unsearchable_reason.empty())
      throw FormatError(o.lattice, "", "cannot be searched: " + lattice->unsearchable_reason);
    if (lattice->params.dynamics.dim != dim)
      throw FormatError(o.lattice, "dim",
                        fmt::format("the lattice is {}D but the map {} is {}D", lattice->params.dynamics.dim, o.map, dim));
  }
  if (o.planner == "lattice") {
    if (!lattice) throw InvalidArgument("--planner lattice needs --lattice FILE");
    if (o.vertices && o.dispersion > 0) throw InvalidArgument("give --vertices or --dispersion, not both");
    std::size_t k = lattice->default_member();
    if (o.vertices) k = o.vertices;
    if (o.dispersion > 0) {
      const auto kk = lattice->vertices_for_dispersion(o.dispersion);
      if (!kk) throw InvalidArgument(fmt::format("no member of {} has dispersion <= {}", o.lattice, o.dispersion));
      k = *kk;
    }
    LatticePlannerOptions po;
    po.lazy = o.lazy && !o.eager;
    po.epsilon = o.epsilon;
    po.heuristic = parse_heuristic_kind(o.heuristic);
    po.record_visited = !o.figure.empty();
    auto graph = lattice->graph(k);
    extra["vertices"] = k;
    extra["dispersion"] = graph->dispersion();
    extra["edges"] = graph->num_edges();
    auto p = std::make_unique<LatticePlanner>(graph, po);
    lp = p.get();
    planner = std::move(p);
  } else if (o.planner == "input-sampling") {
    Dynamics dyn;
    dyn.dim = dim;
    dyn.order = parse_control_kind(o.control) == ControlKind::acc ? 2 : 3;
    double rho = 10;
    if (lattice) {
      dyn.limits = lattice->params.dynamics.limits;
      rho = lattice->params.rho;
    }
    if (o.vmax > 0) dyn.limits.vmax = o.vmax;
    if (o.amax > 0) dyn.limits.amax = o.amax;
    if (o.jmax > 0) dyn.limits.jmax = o.jmax;
    if (o.rho > 0) rho = o.rho;
    if (!lattice && (o.vmax <= 0 || o.amax <= 0))
      throw InvalidArgument("--planner input-sampling needs --lattice FILE (for limits and rho) or --vmax and --amax");
    if (dyn.order == 2) dyn.limits.jmax = kInf;
    // The same baseline as canopy fly and canopy bench (the input capped to the limits).
    InputSamplingOptions io = baseline_options(dyn, rho, BaselineSpec{o.levels, o.u_max, o.dt});
    io.epsilon = o.epsilon;
    io.heuristic = parse_heuristic_kind(o.heuristic);
    io.record_visited = !o.figure.empty();
    extra["control"] = to_string(io.control);
    extra["u_max"] = io.u_max;
    extra["levels"] = io.levels;
    extra["dt"] = io.dt;
    extra["inputs"] = 0;
    auto p = std::make_unique<InputSamplingPlanner>(io);
    extra["inputs"] = p->num_inputs();
    ip = p.get();
    planner = std::move(p);
  } else {
    throw InvalidArgument(fmt::format("--planner must be lattice or input-sampling, got '{}'", o.planner));
  }
  const int order = planner->dynamics().order;

  State start(dim, order);
  if (!o.start.empty()) start = parse_state(o.start, dim, order, "--start");
  else if (md.start) start = State::at_rest(*md.start, order);
  else throw InvalidArgument(fmt::format("--start is needed: {} names no start", o.map));
  VecX goal;
  if (!o.goal.empty()) goal = parse_position(o.goal, dim, "--goal");
  else if (md.goal) goal = *md.goal;
  else throw InvalidArgument(fmt::format("--goal is needed: {} names no goal", o.map));
  if (!(o.goal_tol > 0)) throw InvalidArgument(fmt::format("--goal-tol must be positive, got {}", o.goal_tol));
  if (!(o.budget_ms > 0)) throw InvalidArgument(fmt::format("--budget-ms must be positive, got {}", o.budget_ms));

  const OccupancyGrid map = planning_map(md.grid, o.robot_radius);
  const ClearanceField field = o.dense_check ? ClearanceField() : ClearanceField(map);
  PlanRequest req;
  req.map = &map;
  if (!o.dense_check) req.clearance = &field;
  req.start = start;
  req.goal.position = goal;
  req.goal.tolerance = o.goal_tol;
  req.budget.wall_ms = o.budget_ms;
  if (o.work_budget > 0) req.budget.work_units = static_cast<double>(o.work_budget);
  const PlanResult res = planner->plan(req);

  json j = plan_to_json(res, *planner);
  j["map"] = o.map;
  j["lattice"] = o.lattice.empty() ? json(nullptr) : json(o.lattice);
  j["start"] = {{"position", vec_json(start.pos())}, {"velocity", vec_json(start.vel())}};
  if (order == 3) j["start"]["acceleration"] = vec_json(start.acc());
  j["goal"] = vec_json(goal);
  j["goal_tol"] = o.goal_tol;
  j["robot_radius"] = o.robot_radius;
  j["unknown"] = unknown;
  j["budget_ms"] = o.budget_ms;
  j["work_budget"] = o.work_budget ? json(o.work_budget) : json(nullptr);
  j["options"] = extra;
  j["options"]["lazy"] = o.planner == "lattice" && o.lazy && !o.eager;
  j["options"]["heuristic"] = o.heuristic;
  j["options"]["collision"] = o.dense_check ? "dense" : "traced";
  if (res.status == PlanStatus::invalid_request) throw InvalidArgument("invalid request: " + res.message);
  {
    std::ofstream out(o.out);
    if (!out) throw Error(fmt::format("{}: cannot write the file", o.out));
    out << j.dump(2) << "\n";
  }
  std::printf("%s: %s", planner->name().c_str(), to_string(res.status));
  if (res.solved()) std::printf(", duration %.3f s, cost %.3f", res.trajectory.duration(), res.cost);
  std::printf(", %llu expansions, %llu collision checks, %llu online BVPs, %.2f ms\n",
              static_cast<unsigned long long>(res.stats.expansions),
              static_cast<unsigned long long>(res.stats.collision_checks),
              static_cast<unsigned long long>(res.stats.online_bvps), res.stats.time_ms);
  if (!res.solved()) std::printf("  %s\n", res.message.c_str());

  if (!o.figure.empty()) {
    json fig;
    fig["map"] = map_json(md.grid, map);
    const auto& visited = lp ? lp->visited() : ip->visited();
    json vis = json::array();
    const std::size_t stride = std::max<std::size_t>(1, visited.size() / 20000);
    for (std::size_t i = 0; i < visited.size(); i += stride) vis.push_back(vec_json(visited[i]));
    fig["visited"] = vis;
    json path = json::array();
    if (res.solved()) {
      const double T = res.trajectory.duration();
      const int n = std::max(2, static_cast<int>(T / 0.02));
      for (int i = 0; i <= n; ++i) {
        const double t = T * i / n;
        const VecX p = res.trajectory.eval(0, t), v = res.trajectory.eval(1, t);
        path.push_back({p[0], p[1], v.norm()});
      }
    }
    fig["path"] = path;
    fig["start"] = vec_json(start.pos());
    fig["goal"] = vec_json(goal);
    fig["goal_tol"] = o.goal_tol;
    fig["title"] = fmt::format("{} — {}{}", planner->name(), to_string(res.status),
                               res.solved() ? fmt::format(", {:.2f} s, {:.1f} ms", res.trajectory.duration(),
                                                          res.stats.time_ms)
                                            : "");
    make_figure("plan", fig, o.figure);
  }
  return res.solved() ? kExitOk : kExitFailed;
}

struct VerifyOpts {
  std::string plan, map, topic, goal, unknown = "auto";
  double goal_tol = -1, robot_radius = -1;
};

int run_verify(const VerifyOpts& o) {
  const PlanFile pf = read_plan_json(o.plan);
  json raw;
  {
    std::ifstream in(o.plan);
    raw = json::parse(in, nullptr, false);
  }
  if (pf.status != "solved") {
    std::printf("%s: status %s: there is no trajectory to verify\n", o.plan.c_str(), pf.status.c_str());
    return kExitFailed;
  }
  MapData md = load_map(o.map, {.topic = o.topic});
  std::string unknown = o.unknown;
  if (unknown == "auto" && raw.contains("unknown") && raw["unknown"].is_string()) unknown = raw["unknown"];
  apply_unknown_policy(md.grid, unknown, o.map);
  VerifyOptions vo;
  vo.order = pf.order;
  vo.limits = pf.limits;
  vo.robot_radius = o.robot_radius >= 0 ? o.robot_radius
                    : raw.contains("robot_radius") && raw["robot_radius"].is_number() ? raw["robot_radius"].get<double>()
                                                                                       : 0.3;
  vo.goal_tolerance = o.goal_tol > 0 ? o.goal_tol
                      : raw.contains("goal_tol") && raw["goal_tol"].is_number() ? raw["goal_tol"].get<double>()
                                                                                 : 1.0;
  const int dim = md.grid.dim();
  if (!o.goal.empty()) {
    vo.goal = parse_position(o.goal, dim, "--goal");
  } else if (raw.contains("goal") && raw["goal"].is_array() && static_cast<int>(raw["goal"].size()) == dim) {
    VecX g(dim);
    for (int i = 0; i < dim; ++i) g[i] = raw["goal"][i].get<double>();
    vo.goal = g;
  } else if (md.goal) {
    vo.goal = *md.goal;
  }
  const VerifyReport rep = verify_plan(pf.trajectory, md.grid, vo);
  std::printf("%s (robot radius %.3f m, goal tolerance %.3f m, %s unknown)\n", rep.summary().c_str(), vo.robot_radius,
              vo.goal_tolerance, md.grid.policy().unknown_is_occupied ? "occupied" : "free");
  return rep.ok ? kExitOk : kExitFailed;
}

const Registration reg_plan("plan", [](CLI::App& app) {
  auto o = std::make_shared<PlanOpts>();
  auto* c = app.add_subcommand("plan", "plan once on a map with the lattice planner or the input-sampling baseline");
  c->add_option("--map", o->map, "map file (MPL/JPS YAML, ROS map_server YAML, ROS bag or canopy world)")->required();
  c->add_option("--topic", o->topic, "ROS bag maps: the map topic (default: the first map message)");
  c->add_option("--lattice", o->lattice, "lattice file (the lattice planner's graph; the baseline's limits and rho)");
  c->add_option("--vertices", o->vertices, "family member: the first K vertices (default: the lattice's default member)");
  c->add_option("--dispersion", o->dispersion, "family member: the fewest vertices with dispersion <= D");
  c->add_option("--planner", o->planner, "lattice | input-sampling")->capture_default_str();
  c->add_option("--start", o->start, "start: position, then optionally velocity and acceleration (default: the map's)");
  c->add_option("--goal", o->goal, "goal position (default: the map's)");
  c->add_option("--goal-tol", o->goal_tol, "goal radius [m] (Euclidean)")->capture_default_str();
  c->add_option("--budget-ms", o->budget_ms, "wall-clock budget [ms]")->capture_default_str();
  c->add_option("--work-budget", o->work_budget, "deterministic budget in work units (point-query equivalents under the work model: an online BVP counts 70, a generated state 6)");
  c->add_option("--robot-radius", o->robot_radius, "robot radius [m]")->capture_default_str();
  c->add_option("--unknown", o->unknown, "unknown cells: auto | free | occupied (auto: occupied unless the map has no free cell)")
      ->capture_default_str();
  c->add_option("--epsilon", o->epsilon, "weighted A* inflation (>= 1)")->capture_default_str();
  c->add_option("--heuristic", o->heuristic, "distance | min_time")->capture_default_str();
  c->add_flag("--dense-check", o->dense_check,
              "collision-check edges by dense sampling (default: sphere tracing on the map's clearance field; same guarantee, fewer queries)");
  c->add_flag("--lazy", o->lazy, "lazy collision checking (an edge when its end state is popped; default: eager, every improving edge)");
  c->add_flag("--eager", o->eager, "eager collision checking (the default; overrides --lazy)");
  c->add_option("--control", o->control, "baseline inputs: acc | jerk")->capture_default_str();
  c->add_option("--u-max", o->u_max, "baseline: largest input per axis (capped at amax / dt for jerk inputs, amax for acceleration inputs)")->capture_default_str();
  c->add_option("--levels", o->levels, "baseline: n, 2n+1 input levels per axis")->capture_default_str();
  c->add_option("--dt", o->dt, "baseline: primitive duration [s]")->capture_default_str();
  c->add_option("--vmax", o->vmax, "baseline without --lattice: velocity limit");
  c->add_option("--amax", o->amax, "baseline without --lattice: acceleration limit");
  c->add_option("--jmax", o->jmax, "baseline: jerk limit");
  c->add_option("--rho", o->rho, "baseline without --lattice: time weight (default 10)");
  c->add_option("-o,--output", o->out, "PLAN.json to write")->required();
  c->add_option("--figure", o->figure, "also draw the plan (PNG)");
  c->callback([o] { exit_code() = run_plan(*o); });
});

const Registration reg_verify("verify", [](CLI::App& app) {
  auto o = std::make_shared<VerifyOpts>();
  auto* c = app.add_subcommand("verify", "re-check a PLAN.json independently: dense disc test on the raw map, continuity, limits, goal");
  c->add_option("plan", o->plan, "PLAN.json")->required();
  c->add_option("--map", o->map, "the raw map the plan was made on")->required();
  c->add_option("--topic", o->topic, "ROS bag maps: the map topic (default: the first map message)");
  c->add_option("--robot-radius", o->robot_radius, "robot radius [m] (default: the plan's, else 0.3)");
  c->add_option("--goal", o->goal, "goal position (default: the plan's, else the map's)");
  c->add_option("--goal-tol", o->goal_tol, "goal radius [m] (default: the plan's, else 1)");
  c->add_option("--unknown", o->unknown, "unknown cells: auto (the plan's) | free | occupied")->capture_default_str();
  c->callback([o] { exit_code() = run_verify(*o); });
});

}  // namespace
}  // namespace canopy::cli
