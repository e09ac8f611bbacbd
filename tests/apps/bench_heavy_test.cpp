// Reduced forms of the `canopy bench` experiment suites: they run the canopy binary on few
// maps / seeds with the small test lattice and check the structure of runs.csv and the
// invariants of the results (the success rates of summary.json are those of runs.csv, costs
// and mission times only for successful runs, monotone family ordering, determinism). The
// suites themselves are tested as library functions in tests/experiments; the full runs are
// benchmarks.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kLattice = CANOPY_SOURCE_DIR "/data/lattices/test2d.yaml";

using canopy::test::CmdResult;
CmdResult canopy(const std::string& args) {
  // Lattice builds are cached in the build tree, not in the user's cache.
  static const bool cache_set = ::setenv("CANOPY_CACHE_DIR", CANOPY_BINARY_DIR "/lattice-cache", 1) == 0;
  EXPECT_TRUE(cache_set);
  return canopy::test::run_canopy(args);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("canopy_bench_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

// Writes the test lattice's build config to `path` (creating its directory) with the line
// `from` replaced by `to`; false if the config has no such line or the file was not written.
bool write_test_config_with(const fs::path& path, const std::string& from, const std::string& to) {
  std::ifstream in(kLattice);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string cfg = ss.str();
  const auto at = cfg.find(from);
  if (at == std::string::npos) return false;
  cfg.replace(at, from.size(), to);
  fs::create_directories(path.parent_path());
  std::ofstream(path) << cfg;
  return fs::exists(path);
}

/// A parsed CSV with quoted fields; row[i] maps column name -> value.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> lines;  ///< raw data lines
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

Table read_csv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  t.columns = split_csv_line(line);
  while (std::getline(in, line)) {
    const auto v = split_csv_line(line);
    EXPECT_EQ(v.size(), t.columns.size()) << path << ": " << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < v.size() && i < t.columns.size(); ++i) row[t.columns[i]] = v[i];
    t.rows.push_back(row);
    t.lines.push_back(line);
  }
  return t;
}

bool has_column(const Table& t, const std::string& c) {
  return std::find(t.columns.begin(), t.columns.end(), c) != t.columns.end();
}

/// The columns every suite must write, with success strictly "true" / "false".
void expect_common_structure(const Table& t) {
  ASSERT_TRUE(has_column(t, "planner"));
  ASSERT_TRUE(has_column(t, "seed"));
  ASSERT_TRUE(has_column(t, "success"));
  ASSERT_FALSE(t.rows.empty());
  for (const auto& r : t.rows) {
    EXPECT_TRUE(r.at("success") == "true" || r.at("success") == "false") << r.at("success");
    EXPECT_FALSE(r.at("planner").empty());
    EXPECT_FALSE(r.at("seed").empty());
  }
}

/// Success rate per planner (and per value of `by`, when given) counted from the rows.
std::map<std::string, double> success_rates(const Table& t, const std::string& by = "") {
  std::map<std::string, std::pair<int, int>> c;
  for (const auto& r : t.rows) {
    auto& [ok, n] = c[r.at("planner") + (by.empty() ? "" : "@" + r.at(by))];
    ok += r.at("success") == "true";
    ++n;
  }
  std::map<std::string, double> out;
  for (const auto& [name, v] : c) out[name] = static_cast<double>(v.first) / v.second;
  return out;
}

/// The success rates of summary.json's `entries` (keyed by `name_key`) are those of runs.csv.
void expect_summary_rates(const Table& t, const nlohmann::json& entries, const std::string& name_key,
                          const std::string& prefix = "") {
  const auto rates = success_rates(t);
  ASSERT_EQ(entries.size(), rates.size());
  for (const auto& e : entries) {
    const std::string name = prefix + (e[name_key].is_string() ? e[name_key].get<std::string>() : e[name_key].dump());
    ASSERT_TRUE(rates.count(name)) << name;
    EXPECT_DOUBLE_EQ(e["success_rate"].get<double>(), rates.at(name)) << name;
  }
}

double number(const std::string& s) {
  std::size_t pos = 0;
  const double v = std::stod(s, &pos);
  EXPECT_EQ(pos, s.size()) << s;
  return v;
}

/// The file starts with the PNG signature.
bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return std::string(magic + 1, 3) == "PNG";
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

bool python_has_matplotlib() {
  static const bool ok = std::system("/usr/bin/python3 -c 'import matplotlib, numpy' > /dev/null 2>&1") == 0;
  return ok;
}

/// The density sweep's success rates in summary.json, per planner and density, are those of
/// runs.csv (`column` holds the density of a row).
void expect_density_rates(const Table& t, const nlohmann::json& s, const std::string& column) {
  const auto rates = success_rates(t, column);
  const auto& targets = s["targets"];
  ASSERT_EQ(rates.size(), s["planners"].size() * targets.size());
  for (const auto& p : s["planners"]) {
    ASSERT_EQ(p["success_rate"].size(), targets.size());
    for (std::size_t d = 0; d < targets.size(); ++d) {
      const std::string key = p["name"].get<std::string>() + "@" + fmt::format("{:.6g}", targets[d].get<double>());
      ASSERT_TRUE(rates.count(key)) << key;
      EXPECT_DOUBLE_EQ(p["success_rate"][d].get<double>(), rates.at(key)) << key;
    }
  }
}

std::string dispersion_args(const fs::path& dir, int maps) {
  return "bench dispersion-sweep --quiet --lattice " + kLattice + " --maps " + std::to_string(maps) +
         " --obstacles 12 --work-budget 3000000 -o " + dir.string();
}

TEST(BenchDispersionSweep, RunsCsvStructureAndInvariants) {
  const fs::path dir = fresh_dir("disp");
  const CmdResult r = canopy(dispersion_args(dir, 4) + " --no-figures");
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "runs.csv");
  expect_common_structure(t);
  for (const char* c : {"vertices", "dispersion", "cost", "duration", "expansions", "collision_checks", "time_ms",
                        "status", "verified"})
    EXPECT_TRUE(has_column(t, c)) << c;
  // 4 maps x the 4 members of test2d.yaml.
  ASSERT_EQ(t.rows.size(), 16u);
  std::map<int, double> dispersion_of;
  std::map<std::string, std::set<std::string>> seeds_of;
  int solved = 0;
  for (const auto& row : t.rows) {
    const int v = std::stoi(row.at("vertices"));
    const double d = number(row.at("dispersion"));
    if (dispersion_of.count(v)) {
      EXPECT_DOUBLE_EQ(dispersion_of[v], d);
    }
    dispersion_of[v] = d;
    seeds_of[row.at("planner")].insert(row.at("seed"));
    const bool ok = row.at("success") == "true";
    EXPECT_EQ(ok, row.at("status") == "solved");
    if (ok) {
      ++solved;
      EXPECT_GT(number(row.at("cost")), 0.0);
      EXPECT_GT(number(row.at("duration")), 0.0);
      EXPECT_EQ(row.at("verified"), "true") << "an accepted plan failed the independent check";
    } else {
      // A failure is a failure, never a zero cost.
      EXPECT_EQ(row.at("cost"), "");
      EXPECT_EQ(row.at("duration"), "");
    }
    EXPECT_GT(number(row.at("collision_checks")), 0.0);
  }
  EXPECT_GT(solved, 0) << "nothing solved: the reduced sweep says nothing";
  // Monotone family ordering: more vertices, strictly lower dispersion.
  ASSERT_EQ(dispersion_of.size(), 4u);
  double prev = INFINITY;
  for (const auto& [v, d] : dispersion_of) {
    EXPECT_LT(d, prev) << v << " vertices";
    prev = d;
  }
  for (const auto& [name, seeds] : seeds_of) EXPECT_EQ(seeds.size(), 4u) << name;

  const auto s = read_json(dir / "summary.json");
  ASSERT_EQ(s["members"].size(), 4u);
  expect_summary_rates(t, s["members"], "vertices", "lattice-");
  for (const auto& m : s["members"]) {
    // Cost statistics count only the successful runs.
    EXPECT_EQ(m["cost"]["n"].get<double>(), std::round(m["success_rate"].get<double>() * 4));
  }
  EXPECT_TRUE(fs::exists(dir / "table.md"));
  EXPECT_NE(r.output.find("dispersion"), std::string::npos);
  fs::remove_all(dir);
}

TEST(BenchDispersionSweep, DeterministicAcrossThreadCounts) {
  const fs::path a = fresh_dir("det1"), b = fresh_dir("det2");
  ASSERT_EQ(canopy(dispersion_args(a, 3) + " --no-figures --threads 1").code, 0);
  ASSERT_EQ(canopy(dispersion_args(b, 3) + " --no-figures --threads 2").code, 0);
  const Table ta = read_csv(a / "runs.csv"), tb = read_csv(b / "runs.csv");
  ASSERT_EQ(ta.rows.size(), tb.rows.size());
  for (std::size_t i = 0; i < ta.rows.size(); ++i) {
    for (const auto& c : ta.columns) {
      if (c == "time_ms") continue;  // wall time is a measure, not a result
      EXPECT_EQ(ta.rows[i].at(c), tb.rows[i].at(c)) << "row " << i << " column " << c;
    }
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(BenchDispersionSweep, MakesFigures) {
  if (!python_has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib/numpy (scripts/setup.sh)";
  const fs::path dir = fresh_dir("fig");
  const CmdResult r = canopy(dispersion_args(dir, 2));
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"dispersion_sweep.png", "dispersion_sweep_map.png"}) EXPECT_TRUE(is_png(dir / f)) << f << "\n" << r.output;
  fs::remove_all(dir);
}

TEST(BenchCommand, RejectsBadInput) {
  const fs::path dir = fresh_dir("bad");
  EXPECT_EQ(canopy("bench dispersion-sweep --quiet --lattice /nonexistent/x.yaml --maps 1 -o " + dir.string()).code, 2);
  EXPECT_EQ(canopy("bench dispersion-sweep --quiet --lattice " + kLattice + " --maps -3 -o " + dir.string()).code, 2);
  EXPECT_EQ(canopy("bench no-such-suite -o " + dir.string()).code, 2);
  EXPECT_EQ(canopy("bench dispersion-sweep --maps 1").code, 2);  // -o is required
  EXPECT_EQ(canopy("bench density-sweep --quiet --lattice " + kLattice + " --corridors 3 -2 --seeds 1 -o " + dir.string()).code,
            2);
  // A count of zero is rejected, never read as "the full size".
  const CmdResult seeds0 = canopy("bench forest-mission --quiet --lattice " + kLattice + " --seeds 0 -o " + dir.string());
  EXPECT_EQ(seeds0.code, 2);
  EXPECT_NE(seeds0.output.find("forest-mission: seeds must be >= 1, got 0"), std::string::npos) << seeds0.output;
  const CmdResult maps0 = canopy("bench dispersion-sweep --quiet --lattice " + kLattice + " --maps 0 -o " + dir.string());
  EXPECT_EQ(maps0.code, 2);
  EXPECT_NE(maps0.output.find("dispersion-sweep: maps must be >= 1, got 0"), std::string::npos) << maps0.output;
  EXPECT_EQ(canopy("bench density-sweep --quiet --lattice " + kLattice + " --seeds 0 -o " + dir.string()).code, 2);
  EXPECT_EQ(canopy("bench speed --quiet --lattice " + kLattice + " --seeds 0 -o " + dir.string()).code, 2);
  EXPECT_EQ(canopy("bench forest-mission --quiet --lattice " + kLattice + " --threads -1 -o " + dir.string()).code, 2);
  fs::remove_all(dir);
}

TEST(BenchForestMission, RunsCsvStructureAndInvariants) {
  const fs::path dir = fresh_dir("forest");
  const CmdResult r = canopy("bench forest-mission --quiet --no-figures --lattice " + kLattice +
                       " --seeds 2 --length 24 --width 12 --max-time 40 -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "runs.csv");
  expect_common_structure(t);
  for (const char* c : {"outcome", "mission_time", "mean_speed", "timeouts", "replans", "final_distance"})
    EXPECT_TRUE(has_column(t, c)) << c;
  ASSERT_EQ(t.rows.size(), 4u);  // 2 forests x (adaptive, one baseline)
  std::set<std::string> planners;
  for (const auto& row : t.rows) {
    planners.insert(row.at("planner"));
    const bool ok = row.at("success") == "true";
    EXPECT_EQ(ok, row.at("outcome") == "success");
    EXPECT_NE(row.at("outcome"), "collision");
    EXPECT_NE(row.at("outcome"), "error") << row.at("message");
    if (ok) {
      EXPECT_GT(number(row.at("mission_time")), 0.0);
      // Goal radius 1 m; final_distance is read from the flown trajectory sampled every
      // 0.05 s, so it may lie up to one sample (<= 3 sqrt(2) m/s x 0.05 s) outside the ball.
      EXPECT_LE(number(row.at("final_distance")), 1.0 + 0.05 * 3 * std::sqrt(2.0) + 1e-6);
    } else {
      EXPECT_EQ(row.at("mission_time"), "");
    }
    EXPECT_GE(number(row.at("replans")), 1.0);
  }
  EXPECT_EQ(planners, (std::set<std::string>{"adaptive", "input-sampling-3x3"}));
  const auto s = read_json(dir / "summary.json");
  ASSERT_EQ(s["planners"].size(), 2u);
  expect_summary_rates(t, s["planners"], "name");
  // Every setting but the lattice is the default mission's (what `canopy fly` flies).
  EXPECT_NE(s["mission"].get<std::string>().find("missions/default.yaml"), std::string::npos) << s["mission"];
  EXPECT_EQ(s["setup"]["robot_radius"], 0.25);
  EXPECT_EQ(s["setup"]["budget_ms"], 100);
  EXPECT_EQ(s["setup"]["max_time"], 40);  // --max-time overrides the mission's
  EXPECT_EQ(s["lattices"], nlohmann::json::array({kLattice}));
  for (const auto& p : s["planners"]) {
    EXPECT_EQ(p["distance"]["median"].size(), s["time"].size());
    // The distance to the goal starts at the start's distance.
    EXPECT_NEAR(p["distance"]["median"][0].get<double>(), 20.0, 1e-6);
  }
  fs::remove_all(dir);
}

// --slower-family puts a slower family after the main one in the adaptive planner; --planners
// runs only the named planners, in the suite's order.
TEST(BenchForestMission, SlowerFamiliesAndPlannerSelection) {
  const fs::path dir = fresh_dir("forest_fam");
  // A slower copy of the test lattice: half its speed limit.
  const fs::path slow = dir / "test2d_slow.yaml";
  ASSERT_TRUE(write_test_config_with(slow, "vmax: 3", "vmax: 1.5"));
  const CmdResult r = canopy("bench forest-mission --quiet --no-figures --lattice " + kLattice + " --slower-family " +
                             slow.string() + " --planners input-sampling-3x3 adaptive" +
                             " --seeds 2 --length 24 --width 12 --max-time 40 -o " + dir.string() + "/out");
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "out" / "runs.csv");
  expect_common_structure(t);
  ASSERT_EQ(t.rows.size(), 4u);  // 2 forests x 2 planners
  // The suite's order (adaptive before the baseline), not the order asked for.
  EXPECT_EQ(t.rows[0].at("planner"), "adaptive");
  EXPECT_EQ(t.rows[1].at("planner"), "input-sampling-3x3");
  for (const auto& row : t.rows) {
    EXPECT_NE(row.at("outcome"), "error") << row.at("message");
    EXPECT_NE(row.at("outcome"), "collision");
  }
  const auto s = read_json(dir / "out" / "summary.json");
  ASSERT_EQ(s["slower_families"].size(), 1u);
  ASSERT_EQ(s["planners"].size(), 2u);
  EXPECT_EQ(s["planners"][0]["lattices"], nlohmann::json::array({kLattice, slow.string()}));
  expect_summary_rates(t, s["planners"], "name");
  fs::remove_all(dir);
}

// --world flies a forest generator config (its seed replaced per run) instead of the built-in
// corridor-calibrated forest; --length/--width belong to the built-in one.
TEST(BenchForestMission, WorldFromAGeneratorConfig) {
  const fs::path dir = fresh_dir("forest_world");
  fs::create_directories(dir);
  const fs::path world = dir / "small_clutter.yaml";
  std::ofstream(world) << "generator: forest\ndim: 2\nbounds: {lower: [0, 0], upper: [24, 12]}\nseed: 1\n"
                          "placement: hard_core\nmin_gap: 0.7\nradius: {mean: 0.5, stddev: 0, min: 0.5, max: 0.5}\n"
                          "regions:\n  - {x_min: 0, x_max: 12, density: {corridor_width: 8}}\n"
                          "  - {x_min: 12, x_max: 24, density: {trees_per_m2: 0.06}}\n"
                          "start: [2, 6]\ngoal: [22, 6]\nclear_radius: 2\n";
  const CmdResult r = canopy("bench forest-mission --quiet --no-figures --lattice " + kLattice + " --world " +
                             world.string() + " --seeds 2 --max-time 40 -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "out" / "runs.csv");
  expect_common_structure(t);
  ASSERT_EQ(t.rows.size(), 4u);
  std::set<std::string> seeds;
  for (const auto& row : t.rows) {
    seeds.insert(row.at("seed"));
    EXPECT_NE(row.at("outcome"), "collision");
    EXPECT_NE(row.at("outcome"), "error") << row.at("message");
    EXPECT_GT(number(row.at("trees")), 5.0);
  }
  EXPECT_EQ(seeds, (std::set<std::string>{"1", "2"}));
  const auto s = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(s["world"], world.string());
  ASSERT_EQ(s["setup"]["regions"].size(), 2u);
  EXPECT_EQ(s["setup"]["regions"][1]["target"], "0.06 trees/m²");
  // Drawn at the density asked for (half a tree in 12 m x 12 m either way).
  EXPECT_NEAR(s["setup"]["regions"][1]["trees_per_m2_measured"].get<double>(), 0.06, 0.5 / 144 + 1e-9);
  EXPECT_EQ(s["setup"]["length"], 24);
  expect_summary_rates(t, s["planners"], "name");
  EXPECT_EQ(canopy("bench forest-mission --quiet --lattice " + kLattice + " --world " + world.string() +
                   " --length 30 --seeds 1 -o " + (dir / "out2").string())
                .code,
            2);
  fs::remove_all(dir);
}

// --dim 3: a 3D forest config flown with the default 3D mission (data/missions/default3d.yaml)
// against input-sampling-3x3x3; runs.csv counts the obstacles, summary.json's example carries
// the height band, trunk heights, crowns and logs, and the figure has a side view. A short
// 3D world (24 m) keeps it to a few seconds per mission.
TEST(BenchForestMission, ThreeDimensionalForests) {
  const fs::path dir = fresh_dir("forest3d");
  fs::create_directories(dir);
  const fs::path world = dir / "small3d.yaml";
  std::ofstream(world) << "generator: forest\ndim: 3\nbounds: {lower: [0, 0, 0], upper: [24, 12, 6]}\nseed: 1\n"
                          "placement: jittered_grid\njitter: 0.8\nradius: {mean: 0.25, stddev: 0.05, min: 0.15, max: 0.4}\n"
                          "density: {corridor_width: 3}\ntrunk_height: {min: 2, max: 7}\n"
                          "crowns: {fraction: 0.6, radius: {mean: 1.1, stddev: 0.3, min: 0.6, max: 1.6}}\n"
                          "logs: {per_m2: 0.012, length: {min: 2, max: 5}, thickness: {min: 0.3, max: 0.6}}\n"
                          "start: [2, 6, 2]\ngoal: [22, 6, 2]\nclear_radius: 2\n";
  const bool figures = python_has_matplotlib();
  const CmdResult r = canopy("bench forest-mission --quiet " + std::string(figures ? "" : "--no-figures ") +
                             "--dim 3 --world " + world.string() + " --seeds 1 --max-time 40 -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "out" / "runs.csv");
  expect_common_structure(t);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].at("planner"), "adaptive");
  EXPECT_EQ(t.rows[1].at("planner"), "input-sampling-3x3x3");
  for (const auto& row : t.rows) {
    EXPECT_NE(row.at("outcome"), "collision");
    EXPECT_NE(row.at("outcome"), "error") << row.at("message");
    EXPECT_GT(number(row.at("obstacles")), number(row.at("trees")));  // crowns and logs too
  }
  EXPECT_EQ(t.rows[0].at("outcome"), "success") << t.rows[0].at("message");
  const auto s = read_json(dir / "out" / "summary.json");
  EXPECT_NE(s["mission"].get<std::string>().find("missions/default3d.yaml"), std::string::npos) << s["mission"];
  EXPECT_EQ(s["setup"]["dim"], 3);
  EXPECT_EQ(s["setup"]["height"], 6);
  const auto& ex = s["example"];
  EXPECT_EQ(ex["z_bounds"], nlohmann::json::array({0, 6}));
  ASSERT_FALSE(ex["trees"].empty());
  EXPECT_EQ(ex["trees"][0].size(), 5u);  // x, y, r, z_min, z_max
  EXPECT_FALSE(ex["spheres"].empty());
  EXPECT_EQ(ex["start"].size(), 3u);
  ASSERT_FALSE(ex["paths"][0]["path"].empty());
  EXPECT_EQ(ex["paths"][0]["path"][0].size(), 4u);  // x, y, speed, z
  if (figures) {
    EXPECT_TRUE(is_png(dir / "out" / "forest_mission.png")) << r.output;
  }
  fs::remove_all(dir);
}

TEST(BenchDensitySweep, RunsCsvStructureAndInvariants) {
  const fs::path dir = fresh_dir("density");
  const CmdResult r = canopy("bench density-sweep --quiet --no-figures --lattice " + kLattice +
                       " --seeds 1 --corridors 8 3 --length 20 --max-time 30 -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "runs.csv");
  expect_common_structure(t);
  for (const char* c : {"corridor_target", "corridor_measured", "mean_speed", "mission_time", "outcome"})
    EXPECT_TRUE(has_column(t, c)) << c;
  // 2 densities x 1 seed x (adaptive + 4 members + 2 baselines).
  ASSERT_EQ(t.rows.size(), 14u);
  std::set<std::string> planners;
  for (const auto& row : t.rows) {
    planners.insert(row.at("planner"));
    const bool ok = row.at("success") == "true";
    EXPECT_NE(row.at("outcome"), "collision");
    EXPECT_NE(row.at("outcome"), "error") << row.at("message");
    if (!ok) {
      EXPECT_EQ(row.at("mission_time"), "");
    }
    EXPECT_GE(number(row.at("mean_speed")), 0.0);
    EXPECT_LE(number(row.at("mean_speed")), 3.0 * std::sqrt(2.0) + 1e-6);  // test2d: vmax 3 per axis
  }
  EXPECT_EQ(planners, (std::set<std::string>{"adaptive", "lattice-8", "lattice-16", "lattice-32", "lattice-64",
                                              "input-sampling-3x3", "input-sampling-5x5"}));
  const auto s = read_json(dir / "summary.json");
  expect_density_rates(t, s, "corridor_target");
  fs::remove_all(dir);
}

// The sweep by tree density: forests drawn at the given densities, the density columns filled
// and the corridor target left empty; the summary names its axis.
TEST(BenchDensitySweep, ByTreeDensity) {
  const fs::path dir = fresh_dir("density_d");
  const CmdResult r = canopy("bench density-sweep --quiet --no-figures --lattice " + kLattice +
                             " --seeds 1 --trees-per-m2 0.02 0.1 --length 20 --max-time 30 --baseline-levels 1 -o " +
                             dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("by tree density"), std::string::npos) << r.output;
  const Table t = read_csv(dir / "runs.csv");
  expect_common_structure(t);
  // 2 densities x 1 seed x (adaptive + 4 members + 1 baseline).
  ASSERT_EQ(t.rows.size(), 12u);
  std::map<double, int> per_target;
  for (const auto& row : t.rows) {
    EXPECT_EQ(row.at("corridor_target"), "");
    const double target = number(row.at("density_target"));
    ++per_target[target];
    // Drawn at the density asked for: the tree count is rounded, so the density is within
    // half a tree per forest area (20 m x 20 m) of the target.
    EXPECT_NEAR(number(row.at("density")), target, 0.5 / 400 + 1e-9) << row.at("planner");
    EXPECT_GT(number(row.at("corridor_measured")), 0.0);
    EXPECT_NE(row.at("outcome"), "collision");
    if (row.at("success") != "true") {
      EXPECT_EQ(row.at("mission_time"), "");
    }
  }
  EXPECT_EQ(per_target, (std::map<double, int>{{0.02, 6}, {0.1, 6}}));
  const auto s = read_json(dir / "summary.json");
  expect_density_rates(t, s, "density_target");
  EXPECT_EQ(s["axis"], "trees_per_m2");
  EXPECT_EQ(s["targets"], nlohmann::json::array({0.02, 0.1}));
  EXPECT_FALSE(s.contains("corridors"));
  ASSERT_EQ(s["corridor_measured"].size(), 2u);
  // Denser forests have narrower nearest-neighbour gaps.
  EXPECT_GT(s["corridor_measured"][0].get<double>(), s["corridor_measured"][1].get<double>());
  fs::remove_all(dir);
}

TEST(BenchSpeed, OneTableOfEveryBenchmark) {
  const fs::path dir = fresh_dir("speed");
  const CmdResult r = canopy("bench speed --quiet --no-figures --lattice " + kLattice + " --seeds 1 --small-config " + kLattice +
                       " --reference-dir " CANOPY_REFERENCE_DIR " -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Table t = read_csv(dir / "runs.csv");
  expect_common_structure(t);
  std::set<std::string> benches;
  for (const auto& row : t.rows) {
    benches.insert(row.at("planner"));
    EXPECT_GE(number(row.at("value")), 0.0);
  }
  for (const char* b : {"bvp.solve", "lattice.build (1 thread)", "plan.lattice-8", "plan.lattice-64", "plan.input-sampling",
                        "replan.step"})
    EXPECT_TRUE(benches.count(b)) << b;
  EXPECT_NE(r.output.find("bvp.solve"), std::string::npos);
  // The summary's runs and solved counts are those of runs.csv.
  const auto s = read_json(dir / "summary.json");
  for (const auto& row : s["rows"]) {
    int runs = 0, solved = 0;
    for (const auto& r2 : t.rows)
      if (r2.at("planner") == row["benchmark"].get<std::string>()) ++runs, solved += r2.at("success") == "true";
    EXPECT_EQ(row["runs"].get<int>(), runs) << row["benchmark"];
    EXPECT_EQ(row["solved"].get<int>(), solved) << row["benchmark"];
  }
  fs::remove_all(dir);
}

// On a lattice with a low acceleration limit the baseline's jerk input is capped at amax / dt,
// so that its primitives from rest stay within the limits: with test2d at amax 1.5 the cap is
// 1.5 (the default u_max is 2) and the baseline expands far more than its start.
TEST(BenchSpeed, BaselineInputCappedAtTheAccelerationLimit) {
  const fs::path dir = fresh_dir("speed_amax");
  const fs::path low = dir / "test2d_amax.yaml";
  ASSERT_TRUE(write_test_config_with(low, "amax: 3", "amax: 1.5"));
  const CmdResult r = canopy("bench speed --quiet --no-figures --lattice " + low.string() + " --seeds 1 --small-config " +
                             kLattice + " --reference-dir " CANOPY_REFERENCE_DIR " -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("u_max 1.5"), std::string::npos) << r.output;
  const Table t = read_csv(dir / "out" / "runs.csv");
  bool seen = false;
  for (const auto& row : t.rows)
    if (row.at("planner") == "plan.input-sampling") {
      seen = true;
      EXPECT_GT(number(row.at("expansions")), 10.0);
    }
  EXPECT_TRUE(seen);
  fs::remove_all(dir);
}

}  // namespace
