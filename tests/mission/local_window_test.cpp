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
