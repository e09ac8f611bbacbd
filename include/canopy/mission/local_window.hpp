#pragma once
/// @file The local window of the mission loop: a robot-centred box of the known map, and the
/// local goal on it.
#include <vector>

#include "canopy/map/occupancy_grid.hpp"
#include "canopy/mission/global_planner.hpp"

namespace canopy {

/// The cells of `known` inside the box of `size` (one entry per axis) centred at `center`,
/// aligned to known's cells (the box is rounded out to whole cells and clipped to the map; at
/// least one cell per axis). Keeps known's policy; cells of the box outside the map do not
/// exist in the result (they are outside it, blocked when outside_is_occupied).
OccupancyGrid extract_window(const OccupancyGrid& known, const VecX& center, const VecX& size);

struct LocalGoal {
  bool found = false;
  VecX position;
  bool mission_goal = false;  ///< the mission goal itself lies inside the window
  bool moved = false;         ///< the point was blocked and moved to the nearest free cell
  VecX tangent;               ///< unit direction of the path where it leaves the window (zero at the mission goal)
};

/// The local goal: where the global path (waypoints from the robot to the mission goal)
/// first leaves the window shrunk by `margin` on every side after being in it (a first
/// stretch outside it, the robot being in the margin band at the world's edge, is skipped),
/// or the path's end — the mission goal, clamped into the window — when the path stays
/// inside or never enters. With `world` (the known map the window was cut from), a side of
/// the window that lies on the world's edge is not shrunk: nothing lies beyond it to plan
/// into, and a path running along a wall or the floor within `margin` of it would otherwise
/// leave the shrunk box at the robot (seen on the authors' map: a gap between a trunk and the
/// map's border wall at y < 1.5 put the goal 0.9 m from the robot, which held still until the
/// stuck timer). When that point is blocked on `planning_map` (the window's planning map,
/// under its own policy) it moves to the centre of the nearest free cell (breadth-first over
/// face neighbours); not found when the window has no free cell. An empty path aims straight
/// at the mission goal.
LocalGoal local_goal(const std::vector<VecX>& global_path, const VecX& mission_goal,
                     const OccupancyGrid& planning_map, double margin, const OccupancyGrid* world = nullptr);

}  // namespace canopy
