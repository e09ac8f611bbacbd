#pragma once
/// @file canopy's replanning loop driven by messages (docs/architecture.md, "ROS 1 node").
///
/// Valid C++17 (the ROS side includes it); implemented in C++20 on canopy's API. The message
/// callbacks call on_map / on_odometry / on_goal: they validate and convert the message and
/// store it (rejecting bad ones, each kind of problem reported once until a good message of
/// that topic arrives). A planning thread runs canopy::ReplanLoop: a mission starts from rest
/// at the odometry position once a map, odometry and a goal are there; cycle k runs at
/// mission start + t_k on the wall clock and publishes the committed trajectory with the
/// verified braking trajectory after it.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "messages.hpp"

namespace canopy_ros {

/// The node's own settings (ROS private parameters; README "ROS 1 node").
struct NodeSettings {
  std::string mission;  ///< mission file; "" = canopy's default mission (data_file("missions/default.yaml"))
  /// Mission-file fields set by parameters: (path below the node's namespace, e.g.
  /// "global/resolution", YAML text of the value). They replace the file's values.
  std::vector<std::pair<std::string, std::string>> overrides;
  std::string frame_id = "map";    ///< every input must be in this frame; outputs are
  double sample_rate = 20;         ///< [Hz] trajectory points (plus every polynomial junction)
  int occupied_threshold = 50;     ///< map cells >= this (percent) are occupied, 0 <= v < it free
  double max_start_speed = 0.25;   ///< [m/s] a mission starts only when the odometry is this slow
  double tracking_tolerance = 1.0; ///< [m] warn when the odometry is farther from the reference
  std::string lattice_cache_dir;   ///< "" = canopy's default cache ($CANOPY_CACHE_DIR, ...)
  bool publish_markers = true;
};

/// Checks that the node's own settings make sense; throws std::invalid_argument naming the
/// parameter.
void validate(const NodeSettings& settings);

class OnlineReplanner {
 public:
  /// Reads the mission file with the overrides and builds the planner with make_planner
  /// (lattice configs are built once and cached: the first start can take minutes). Throws
  /// std::exception with a message naming the file, field or parameter on bad input.
  OnlineReplanner(NodeSettings settings, Outputs& outputs);
  ~OnlineReplanner();
  OnlineReplanner(const OnlineReplanner&) = delete;
  OnlineReplanner& operator=(const OnlineReplanner&) = delete;

  /// One line per setting in force (mission source, planner, period, budget, timing, frame).
  std::string describe() const;

  void on_map(const GridMessage& map);
  void on_odometry(const OdometryMessage& odometry);
  void on_goal(const GoalMessage& goal);

  /// Starts / stops the planning thread (stop: waits for the current cycle; idempotent).
  void start();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace canopy_ros
