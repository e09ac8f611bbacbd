#include "canopy/sim/mission_file.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "canopy/core/error.hpp"

namespace canopy {

namespace {

namespace fs = std::filesystem;

struct Reader {
  const std::string& file;

  void check_keys(const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed) const {
    if (!n.IsMap()) throw FormatError(file, where.empty() ? "<root>" : where, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : n) {
      // A key that is itself a mapping or a list (`{a: 1}: 2`) is no field name; as<string>()
      // would throw a YAML exception past the reader (found by mission_file_fuzz).
      if (!kv.first.IsScalar())
        throw FormatError(file, where.empty() ? "<root>" : where, "keys must be plain names");
      const auto key = kv.first.as<std::string>();
      if (!allowed.count(key)) throw FormatError(file, where.empty() ? key : where + "." + key, "unknown key");
      if (!seen.insert(key).second) throw FormatError(file, where.empty() ? key : where + "." + key, "given twice");
    }
  }
  double number(const YAML::Node& n, const std::string& field, double lo, bool lo_open = true) const {
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw FormatError(file, field, "expected a number");
    }
    if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)))
      throw FormatError(file, field, fmt::format("must be {} {}", lo_open ? ">" : ">=", lo));
    return v;
  }
  bool boolean(const YAML::Node& n, const std::string& field) const {
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      throw FormatError(file, field, "expected true or false");
    }
  }
  int integer(const YAML::Node& n, const std::string& field, int lo) const {
    int v;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      throw FormatError(file, field, "expected an integer");
    }
    if (v < lo) throw FormatError(file, field, fmt::format("must be >= {}", lo));
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) throw FormatError(file, field, "expected a string");
    return n.as<std::string>();
  }
};

}  // namespace

const char* to_string(PlannerKind k) {
  switch (k) {
    case PlannerKind::adaptive: return "adaptive";
    case PlannerKind::lattice: return "lattice";
    case PlannerKind::input_sampling: return "input-sampling";
  }
  return "?";
}

PlannerKind parse_planner_kind(const std::string& s) {
  if (s == "adaptive") return PlannerKind::adaptive;
  if (s == "lattice") return PlannerKind::lattice;
  if (s == "input-sampling") return PlannerKind::input_sampling;
  throw InvalidArgument(fmt::format("planner '{}': expected adaptive, lattice or input-sampling", s));
}

MissionFile parse_mission_file(const std::string& yaml, const std::string& source, const std::string& base_dir) {
  MissionFile m;
  m.source = source;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw FormatError(source, "", fmt::format("not valid YAML: {}", e.msg));
  }
  if (root.IsNull()) return m;
  const Reader r{source};
  r.check_keys(root, "",
               {"planner", "lattices", "vertices", "replan_period", "budget_ms", "timing", "ms_per_check", "checks_per_bvp", "checks_per_generated", "checks_per_bound",
                "robot_radius", "window_size", "local_goal_margin", "local_goal_tolerance", "goal_tolerance", "global",
                "sensor", "map_resolution", "max_time", "stuck_time", "progress_distance", "adaptive",
                "input_sampling", "lazy", "description", "objective", "cruise_fraction", "target_offsets", "shot_radius",
                "unfinished_penalty", "plan_hysteresis", "stop_at_goal", "stop_speed", "progress_window", "progress_min",
                "braking_target", "obstacle_heuristic", "epsilon", "cost_to_go", "world_anchor", "root_primitives", "retreat_distance",
                "retreat_after", "detour_ratio", "detour_streak"});
  MissionConfig& mc = m.sim.mission;
  PlannerSpec& ps = m.planner;
  if (auto n = root["planner"]) {
    try {
      ps.kind = parse_planner_kind(r.text(n, "planner"));
    } catch (const InvalidArgument&) {
      throw FormatError(source, "planner", "expected adaptive, lattice or input-sampling");
    }
  }
  if (auto n = root["description"]) m.description = r.text(n, "description");
  if (auto n = root["lattices"]) {
    if (!n.IsSequence() || n.size() == 0) throw FormatError(source, "lattices", "expected a non-empty list of paths");
    for (std::size_t i = 0; i < n.size(); ++i) {
      const fs::path p = r.text(n[i], fmt::format("lattices[{}]", i));
      ps.lattices.push_back((p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string());
    }
  }
  if (auto n = root["vertices"]) ps.vertices = static_cast<std::size_t>(r.integer(n, "vertices", 0));
  if (auto n = root["replan_period"]) mc.replan_period = r.number(n, "replan_period", 0);
  if (auto n = root["budget_ms"]) mc.budget_ms = r.number(n, "budget_ms", 0);
  if (auto n = root["timing"]) {
    const std::string t = r.text(n, "timing");
    if (t != "work" && t != "wall") throw FormatError(source, "timing", "expected work or wall");
    mc.timing = parse_timing_mode(t);
  }
  if (auto n = root["ms_per_check"]) mc.work.ms_per_check = r.number(n, "ms_per_check", 0);
  if (auto n = root["checks_per_bvp"]) mc.work.checks_per_bvp = r.number(n, "checks_per_bvp", 0, false);
  if (auto n = root["checks_per_generated"]) mc.work.checks_per_generated = r.number(n, "checks_per_generated", 0, false);
  if (auto n = root["checks_per_bound"]) mc.work.checks_per_bound = r.number(n, "checks_per_bound", 0, false);
  if (auto n = root["robot_radius"]) mc.robot_radius = r.number(n, "robot_radius", 0, false);
  if (auto n = root["window_size"]) {
    if (!n.IsSequence() || n.size() < 2 || n.size() > 3)
      throw FormatError(source, "window_size", "expected a list of 2 or 3 numbers");
    mc.window_size.resize(static_cast<int>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i)
      mc.window_size[static_cast<int>(i)] = r.number(n[i], fmt::format("window_size[{}]", i), 0);
  }
  if (auto n = root["local_goal_margin"]) mc.local_goal_margin = r.number(n, "local_goal_margin", 0, false);
  if (auto n = root["retreat_distance"]) mc.retreat_distance = r.number(n, "retreat_distance", 0, false);
  if (auto n = root["detour_ratio"]) {
    mc.detour_ratio = r.number(n, "detour_ratio", 0, false);
    if (mc.detour_ratio > 0 && mc.detour_ratio < 1) throw FormatError(source, "detour_ratio", "must be 0 or >= 1");
  }
  if (auto n = root["detour_streak"]) mc.detour_streak = r.integer(n, "detour_streak", 1);
  if (auto n = root["retreat_after"]) mc.retreat_after = r.integer(n, "retreat_after", 1);
  if (auto n = root["local_goal_tolerance"]) mc.local_goal_tolerance = r.number(n, "local_goal_tolerance", 0);
  if (auto n = root["goal_tolerance"]) mc.goal_tolerance = r.number(n, "goal_tolerance", 0);
  if (auto n = root["objective"]) {
    try {
      mc.objective = parse_local_objective(r.text(n, "objective"));
    } catch (const InvalidArgument&) {
      throw FormatError(source, "objective", "expected ball or target");
    }
  }
  if (auto n = root["target_offsets"]) {
    if (!n.IsSequence()) throw FormatError(source, "target_offsets", "expected a list of offsets [m]");
    mc.target_offsets.clear();
    for (std::size_t i = 0; i < n.size(); ++i) mc.target_offsets.push_back(r.number(n[i], "target_offsets", 0));
  }
  if (auto n = root["cruise_fraction"]) {
    mc.cruise_fraction = r.number(n, "cruise_fraction", 0);
    if (mc.cruise_fraction > 1) throw FormatError(source, "cruise_fraction", "must be in (0, 1]");
  }
  if (auto n = root["shot_radius"]) mc.shot_radius = r.number(n, "shot_radius", 0, false);
  if (auto n = root["unfinished_penalty"]) mc.unfinished_penalty = r.number(n, "unfinished_penalty", 0, false);
  if (auto n = root["plan_hysteresis"]) {
    mc.plan_hysteresis = r.number(n, "plan_hysteresis", 0, false);
    if (!(mc.plan_hysteresis < 1)) throw FormatError(source, "plan_hysteresis", "must be < 1");
  }
  if (auto n = root["stop_at_goal"]) mc.stop_at_goal = r.boolean(n, "stop_at_goal");
  if (auto n = root["stop_speed"]) mc.stop_speed = r.number(n, "stop_speed", 0);
  if (auto n = root["progress_window"]) mc.progress_window = r.number(n, "progress_window", 0);
  if (auto n = root["progress_min"]) mc.progress_min = r.number(n, "progress_min", 0, false);
  for (const char* key : {"braking_target", "obstacle_heuristic"}) {
    if (auto n = root[key]) (std::string(key) == "braking_target" ? mc.braking_target : mc.obstacle_heuristic) = r.boolean(n, key);
  }
  if (auto g = root["global"]) {
    r.check_keys(g, "global", {"resolution", "algorithm", "replan_period", "switch_margin", "clearance", "clearance_cost", "clearance_distance"});
    if (auto n = g["switch_margin"]) mc.global.switch_margin = r.number(n, "global.switch_margin", 0, false);
    if (auto n = g["clearance"]) mc.global.clearance = r.number(n, "global.clearance", 0, false);
    if (auto n = g["clearance_cost"]) mc.global.clearance_cost = r.number(n, "global.clearance_cost", 0, false);
    if (auto n = g["clearance_distance"]) mc.global.clearance_distance = r.number(n, "global.clearance_distance", 0);
    if (auto n = g["resolution"]) mc.global.resolution = r.number(n, "global.resolution", 0);
    if (auto n = g["replan_period"]) mc.global.replan_period = r.number(n, "global.replan_period", 0);
    if (auto n = g["algorithm"]) {
      try {
        mc.global.algorithm = parse_grid_search(r.text(n, "global.algorithm"));
      } catch (const InvalidArgument& e) {
        throw FormatError(source, "global.algorithm", e.what());
      }
    }
  }
  if (auto s = root["sensor"]) {
    r.check_keys(s, "sensor", {"range", "rays_3d"});
    if (auto n = s["range"]) m.sim.sensor.range = r.number(n, "sensor.range", 0);
    if (auto n = s["rays_3d"]) m.sim.sensor.rays_3d = r.integer(n, "sensor.rays_3d", 1);
  }
  if (auto n = root["map_resolution"]) m.sim.map_resolution = r.number(n, "map_resolution", 0);
  if (auto n = root["max_time"]) m.sim.max_time = r.number(n, "max_time", 0);
  if (auto n = root["stuck_time"]) m.sim.stuck_time = r.number(n, "stuck_time", 0);
  if (auto n = root["progress_distance"]) m.sim.progress_distance = r.number(n, "progress_distance", 0);
  if (auto a = root["adaptive"]) {
    r.check_keys(a, "adaptive",
                 {"window", "overrun_count", "failure_count", "easy_margin", "easy_block", "memory", "speedup_streak", "speedup_progress"});
    AdaptiveParams& p = ps.adaptive;
    if (auto n = a["window"]) p.window = r.integer(n, "adaptive.window", 1);
    if (auto n = a["overrun_count"]) p.overrun_count = r.integer(n, "adaptive.overrun_count", 1);
    if (auto n = a["failure_count"]) p.failure_count = r.integer(n, "adaptive.failure_count", 1);
    if (auto n = a["easy_margin"]) p.easy_margin = r.number(n, "adaptive.easy_margin", 0);
    if (auto n = a["easy_block"]) p.easy_block = r.integer(n, "adaptive.easy_block", 0);
    if (auto n = a["memory"]) p.memory = r.integer(n, "adaptive.memory", 1);
    if (auto n = a["speedup_streak"]) p.speedup_streak = r.integer(n, "adaptive.speedup_streak", 1);
    if (auto n = a["speedup_progress"]) p.speedup_progress = r.integer(n, "adaptive.speedup_progress", 0);
    try {
      p.validate();
    } catch (const InvalidArgument& e) {
      throw FormatError(source, "adaptive", e.what());
    }
  }
  if (auto a = root["input_sampling"]) {
    r.check_keys(a, "input_sampling", {"u_max", "levels", "dt"});
    if (auto n = a["u_max"]) ps.baseline.u_max = r.number(n, "input_sampling.u_max", 0);
    if (auto n = a["levels"]) ps.baseline.levels = r.integer(n, "input_sampling.levels", 1);
    if (auto n = a["dt"]) ps.baseline.dt = r.number(n, "input_sampling.dt", 0);
    try {
      ps.baseline.validate();
    } catch (const InvalidArgument& e) {
      throw FormatError(source, "input_sampling", e.what());
    }
  }
  if (auto n = root["cost_to_go"]) ps.cost_to_go = r.boolean(n, "cost_to_go");
  if (auto n = root["world_anchor"]) ps.world_anchor = r.boolean(n, "world_anchor");
  if (auto n = root["root_primitives"]) ps.root_primitives = r.boolean(n, "root_primitives");
  if (auto n = root["epsilon"]) {
    ps.epsilon = r.number(n, "epsilon", 1, false);
  }
  if (auto n = root["lazy"]) ps.check = r.boolean(n, "lazy") ? CheckMode::lazy : CheckMode::eager;
  if (mc.budget_ms > mc.replan_period * 1000)
    throw FormatError(source, "budget_ms", "must not exceed the replan period (the planning latency)");
  return m;
}

MissionFile read_mission_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(path, "", "cannot open the mission file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_mission_file(ss.str(), path, fs::path(path).parent_path().string());
}

}  // namespace canopy
