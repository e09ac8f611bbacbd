#pragma once
// What the ROS integration test (C++17, ROS side) needs from canopy (C++20): a forest map to
// publish and the independent check of a received trajectory. Plain C++17 header.
#include <cstdint>
#include <string>
#include <vector>

#include "messages.hpp"

namespace canopy_ros::test {

/// A seeded 2D forest rasterised for nav_msgs/OccupancyGrid: data x-fastest, 100 occupied, 0 free,
/// -1 unknown.
struct ForestMap {
  double resolution = 0.1;
  double origin_x = 0, origin_y = 0;
  int width = 0, height = 0;
  std::vector<std::int8_t> data;
  double start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;
  double tree_x = 0, tree_y = 0;  ///< centre of a tree (for a goal inside an obstacle)
};
ForestMap forest_map(std::uint64_t seed);
/// A map in the MPL / JPS YAML format (the reference data's), with its start and goal.
ForestMap reference_map(const std::string& mpl_yaml);

struct TrajectoryCheck {
  bool ok = false;
  std::string report;  ///< verify_plan's summary and any finding of this check
  double duration = 0;
  double end_x = 0, end_y = 0;
};

/// Rebuilds the trajectory from its points (quintic Hermite through position, velocity and
/// acceleration of consecutive points: exact for canopy's q = 3 trajectories, whose
/// polynomial junctions are points) and checks it with canopy::verify_plan on `map` (robot
/// radius, continuity, |v| <= vmax and |a| <= amax of `lattice_config`, the start within
/// 1e-6 m of `start` when `check_start`), plus: no point of the map's unknown or outside space.
TrajectoryCheck check_trajectory(const ForestMap& map, const std::vector<TrajectoryPoint>& points, double robot_radius,
                                 const std::string& lattice_config, bool check_start, double start_x, double start_y);

}  // namespace canopy_ros::test
