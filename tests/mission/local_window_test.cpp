// The local goal on the path, at the edge of the world as well as in the open.
#include <gtest/gtest.h>

#include "common/test_helpers.hpp"

#include "canopy/mission/local_window.hpp"

using namespace canopy;
using canopy::test::v2;

TEST(LocalGoal, WherethePathLeavesTheShrunkWindow) {
  const OccupancyGrid window(2, v2(0, 0), 0.1, {200, 200, 1});  // 20 m x 20 m, free
  const LocalGoal g = local_goal({v2(10, 10), v2(30, 10)}, v2(30, 10), window, 1.5);
  ASSERT_TRUE(g.found);
  EXPECT_FALSE(g.mission_goal);
  EXPECT_NEAR(g.position[0], 18.5, 1e-9);
  EXPECT_NEAR(g.position[1], 10.0, 1e-9);
}

TEST(LocalGoal, TheMissionGoalWhenThePathStaysInside) {
  const OccupancyGrid window(2, v2(0, 0), 0.1, {200, 200, 1});
  const LocalGoal g = local_goal({v2(10, 10), v2(12, 14), v2(15, 15)}, v2(15, 15), window, 1.5);
  ASSERT_TRUE(g.found);
  EXPECT_TRUE(g.mission_goal);
  EXPECT_NEAR((g.position - v2(15, 15)).norm(), 0.0, 1e-9);
}

// The robot overshot the goal into the margin band of a window clipped at the world's edge
// (x = 40): its path back starts and bends outside the shrunk box. The goal must be the
// mission goal, not the robot's own position clamped into the box (seen in missions: the
// robot then held still beside the goal until the stuck timer).
TEST(LocalGoal, ARobotInTheEdgeBandStillHeadsForTheMissionGoal) {
  const OccupancyGrid window(2, v2(20, 0), 0.1, {200, 160, 1});  // x 20..40, y 0..16
  const VecX goal = v2(38, 8);
  const LocalGoal g = local_goal({v2(39.2, 8.4), v2(38.9, 8.1), goal}, goal, window, 1.5);
  ASSERT_TRUE(g.found);
  EXPECT_TRUE(g.mission_goal);
  EXPECT_NEAR((g.position - goal).norm(), 0.0, 1e-9);
  // A path that never enters the box heads for its end, inside the window.
  const LocalGoal h = local_goal({v2(39.2, 8.4), v2(39.6, 12.0)}, v2(39.6, 12.0), window, 1.5);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR((h.position - v2(39.6, 12.0)).norm(), 0.0, 1e-9);
}

// A path along the world's edge (a gap between a trunk and the border wall, within the margin
// of it): the side of the window on the world's edge keeps no margin, so the goal is where the
// path leaves the window ahead, not a step from the robot (the authors' map: the robot held
// still 0.9 m from such a goal until the stuck timer).
TEST(LocalGoal, NoMarginOnASideOnTheWorldsEdge) {
  const OccupancyGrid world(2, v2(0, 0), 0.1, {800, 100, 1});    // 80 m x 10 m
  const OccupancyGrid window(2, v2(0, 0), 0.1, {200, 80, 1});    // x 0..20, y 0..8: clipped at x = 0, y = 0
  const std::vector<VecX> path = {v2(10, 2), v2(11, 1), v2(30, 1)};
  const LocalGoal with = local_goal(path, v2(30, 1), window, 1.5, &world);
  ASSERT_TRUE(with.found);
  EXPECT_FALSE(with.mission_goal);
  EXPECT_NEAR(with.position[0], 18.5, 1e-9);  // the interior side at x = 20 keeps its margin
  EXPECT_NEAR(with.position[1], 1.0, 1e-9);
  // Without the world every side is shrunk: the path leaves the box at y = 1.5, next to the robot.
  const LocalGoal without = local_goal(path, v2(30, 1), window, 1.5);
  ASSERT_TRUE(without.found);
  EXPECT_LT((without.position - v2(10, 2)).norm(), 1.0);
}
