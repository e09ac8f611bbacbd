// Mission files: defaults, every field read, bad input rejected naming the field.
#include <gtest/gtest.h>

#include "canopy/core/error.hpp"
#include "canopy/experiments/factory.hpp"
#include "canopy/sim/mission_file.hpp"

namespace canopy {
namespace {

TEST(MissionFile, DefaultsAndFields) {
  const MissionFile d = parse_mission_file("", "m.yaml", "/base");
  EXPECT_EQ(d.planner.kind, PlannerKind::adaptive);
  EXPECT_TRUE(d.planner.lattices.empty());
  EXPECT_EQ(d.planner.check, CheckMode::planner_default);
  EXPECT_FALSE(d.planner.cost_to_go);
  const MissionFile m = parse_mission_file(R"(planner: lattice
lattices: [a.yaml, /abs/b.lattice]
vertices: 50
replan_period: 0.5
budget_ms: 200
timing: wall
robot_radius: 0.3
window_size: [16, 12]
global: {resolution: 0.5, algorithm: astar, clearance: 0.2, clearance_cost: 2, clearance_distance: 0.4}
retreat_distance: 2.5
retreat_after: 6
detour_ratio: 2.5
detour_streak: 4
sensor: {range: 8}
adaptive: {window: 4, easy_margin: 0.2, speedup_progress: 3}
lazy: true
cost_to_go: true
target_offsets: [0.25, 0.5]
plan_hysteresis: 0.1
world_anchor: true
root_primitives: true
)",
                                           "m.yaml", "/base");
  EXPECT_EQ(m.planner.kind, PlannerKind::lattice);
  ASSERT_EQ(m.planner.lattices.size(), 2u);
  EXPECT_EQ(m.planner.lattices[0], "/base/a.yaml");
  EXPECT_EQ(m.planner.lattices[1], "/abs/b.lattice");
  EXPECT_EQ(m.planner.vertices, 50u);
  EXPECT_DOUBLE_EQ(m.sim.mission.replan_period, 0.5);
  EXPECT_EQ(m.sim.mission.timing, TimingMode::wall);
  EXPECT_DOUBLE_EQ(m.sim.mission.window_size[1], 12.0);
  EXPECT_EQ(m.sim.mission.global.algorithm, GridSearch::astar);
  EXPECT_DOUBLE_EQ(m.sim.mission.global.clearance, 0.2);
  EXPECT_DOUBLE_EQ(d.sim.mission.global.clearance, 0.0);
  EXPECT_DOUBLE_EQ(m.sim.mission.global.clearance_cost, 2.0);
  EXPECT_DOUBLE_EQ(m.sim.mission.global.clearance_distance, 0.4);
  EXPECT_DOUBLE_EQ(d.sim.mission.global.clearance_cost, 0.0);
  EXPECT_DOUBLE_EQ(m.sim.mission.retreat_distance, 2.5);
  EXPECT_EQ(m.sim.mission.retreat_after, 6);
  EXPECT_EQ(d.sim.mission.retreat_distance, 0.0);
  EXPECT_DOUBLE_EQ(m.sim.mission.detour_ratio, 2.5);
  EXPECT_EQ(d.sim.mission.detour_ratio, 0.0);
  EXPECT_EQ(m.sim.mission.detour_streak, 4);
  EXPECT_DOUBLE_EQ(m.sim.sensor.range, 8.0);
  EXPECT_EQ(m.planner.adaptive.window, 4);
  EXPECT_EQ(m.planner.adaptive.speedup_progress, 3);
  EXPECT_EQ(d.planner.adaptive.speedup_progress, 0);
  EXPECT_EQ(m.planner.check, CheckMode::lazy);
  EXPECT_TRUE(m.planner.cost_to_go);
  EXPECT_EQ(m.sim.mission.target_offsets, (std::vector<double>{0.25, 0.5}));
  EXPECT_TRUE(d.sim.mission.target_offsets.empty());
  EXPECT_DOUBLE_EQ(m.sim.mission.plan_hysteresis, 0.1);
  EXPECT_EQ(d.sim.mission.plan_hysteresis, 0.0);
  EXPECT_TRUE(m.planner.world_anchor);
  EXPECT_FALSE(d.planner.world_anchor);
  EXPECT_TRUE(m.planner.root_primitives);
  EXPECT_FALSE(d.planner.root_primitives);
  // The primitives are the baseline's grid: the factory hands it to the lattice planners.
  EXPECT_TRUE(lattice_planner_options(m.planner).root_primitives.has_value());
  EXPECT_FALSE(lattice_planner_options(d.planner).root_primitives.has_value());
}

void expect_rejected(const std::string& yaml, const std::string& field) {
  try {
    parse_mission_file(yaml, "m.yaml", ".");
    ADD_FAILURE() << "accepted: " << yaml;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "m.yaml");
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(MissionFile, RejectsBadInput) {
  expect_rejected("budget_ms: 50\nbudget_ms: 60\n", "budget_ms");
  expect_rejected("planner: rrt\n", "planner");
  expect_rejected("budget_ms: -1\n", "budget_ms");
  expect_rejected("budget_ms: 500\n", "budget_ms");  // above the 0.25 s replan period
  expect_rejected("timing: fast\n", "timing");
  expect_rejected("speed: 3\n", "speed");
  expect_rejected("global: {algorithm: bfs}\n", "global.algorithm");
  expect_rejected("sensor: {range: zero}\n", "sensor.range");
  expect_rejected("window_size: [1]\n", "window_size");
  expect_rejected("adaptive: {window: 1, overrun_count: 2}\n", "adaptive");
  expect_rejected("lattices: []\n", "lattices");
  expect_rejected("cost_to_go: sometimes\n", "cost_to_go");
  expect_rejected("global: {clearance: -1}\n", "global.clearance");
  expect_rejected("global: {clearance_cost: -1}\n", "global.clearance_cost");
  expect_rejected("global: {clearance_distance: 0}\n", "global.clearance_distance");
  expect_rejected("retreat_distance: -1\n", "retreat_distance");
  expect_rejected("retreat_after: 0\n", "retreat_after");
  expect_rejected("detour_ratio: 0.5\n", "detour_ratio");
  expect_rejected("target_offsets: 0.3\n", "target_offsets");
  expect_rejected("adaptive: {speedup_progress: -2}\n", "adaptive.speedup_progress");
  expect_rejected("target_offsets: [0.3, 0]\n", "target_offsets");
  expect_rejected("plan_hysteresis: -0.1\n", "plan_hysteresis");
  expect_rejected("plan_hysteresis: 1\n", "plan_hysteresis");
  expect_rejected("world_anchor: sometimes\n", "world_anchor");
  expect_rejected("root_primitives: 3\n", "root_primitives");
  expect_rejected("[1, 2\n", "");
  EXPECT_THROW(read_mission_file("/nonexistent/mission.yaml"), FormatError);
}

}  // namespace
}  // namespace canopy
