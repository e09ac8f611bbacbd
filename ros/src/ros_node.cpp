// canopy_ros_node: canopy's adaptive replanning loop as a ROS 1 node (README "ROS 1 node";
// docs/architecture.md "ROS 1 node"). This file is the ROS side (C++17): it copies message
// fields into canopy_ros's plain structs and back; OnlineReplanner (C++20) does the rest.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <exception>
#include <memory>

#include "online_replanner.hpp"
#include "ros_params.hpp"
#include "voxel_map.hpp"

namespace canopy_ros {
namespace {

/// geometry_msgs::Point or geometry_msgs::Vector3 from a Vec3.
template <class Msg>
Msg xyz(const Vec3& v) {
  Msg out;
  out.x = v.x;
  out.y = v.y;
  out.z = v.z;
  return out;
}
geometry_msgs::Vector3 vector3(const Vec3& v) { return xyz<geometry_msgs::Vector3>(v); }
geometry_msgs::Point point(const Vec3& v) { return xyz<geometry_msgs::Point>(v); }

Vec3 vec3(const geometry_msgs::Point& p) { return Vec3{p.x, p.y, p.z}; }
Vec3 vec3(const geometry_msgs::Vector3& p) { return Vec3{p.x, p.y, p.z}; }
Quaternion quaternion(const geometry_msgs::Quaternion& q) { return Quaternion{q.x, q.y, q.z, q.w}; }

/// Publications and logging through roscpp (publishers are thread-safe).
class RosOutputs final : public Outputs {
 public:
  explicit RosOutputs(ros::NodeHandle& pnh)
      : trajectory_(pnh.advertise<trajectory_msgs::MultiDOFJointTrajectory>("trajectory", 1)),
        path_(pnh.advertise<nav_msgs::Path>("path", 1, /*latch=*/true)),
        markers_(pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, /*latch=*/true)) {}

  void publish_trajectory(const TrajectoryOutput& t) override {
    trajectory_msgs::MultiDOFJointTrajectory msg;
    nav_msgs::Path path;
    msg.header.stamp = ros::Time(t.stamp);
    msg.header.frame_id = t.frame_id;
    msg.joint_names.push_back(t.joint_name);
    path.header = msg.header;
    for (const TrajectoryPoint& p : t.points) {
      trajectory_msgs::MultiDOFJointTrajectoryPoint q;
      geometry_msgs::Transform tf;
      tf.translation = vector3(p.position);
      tf.rotation.w = 1;
      q.transforms.push_back(tf);
      geometry_msgs::Twist v, a;
      v.linear = vector3(p.velocity);
      a.linear = vector3(p.acceleration);
      q.velocities.push_back(v);
      q.accelerations.push_back(a);
      q.time_from_start = ros::Duration(p.time_from_start);
      msg.points.push_back(q);
      geometry_msgs::PoseStamped pose;
      pose.header.frame_id = t.frame_id;
      pose.header.stamp = ros::Time(t.stamp + p.time_from_start);
      pose.pose.position = point(p.position);
      pose.pose.orientation.w = 1;
      path.poses.push_back(pose);
    }
    trajectory_.publish(msg);
    path_.publish(path);
  }

  void publish_markers(const std::vector<MarkerOutput>& markers, const std::string& frame_id, double stamp) override {
    visualization_msgs::MarkerArray array;
    for (const MarkerOutput& m : markers) {
      visualization_msgs::Marker v;
      v.header.frame_id = frame_id;
      v.header.stamp = ros::Time(stamp);
      v.ns = m.ns;
      v.id = m.id;
      v.action = m.remove ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
      v.pose.orientation.w = 1;
      switch (m.shape) {
        case MarkerOutput::Shape::line_strip:
          v.type = visualization_msgs::Marker::LINE_STRIP;
          v.scale.x = m.scale;
          for (const Vec3& p : m.points) v.points.push_back(point(p));
          break;
        case MarkerOutput::Shape::sphere:
          v.type = visualization_msgs::Marker::SPHERE;
          v.pose.position = point(m.position);
          v.scale.x = v.scale.y = v.scale.z = m.scale;
          break;
        case MarkerOutput::Shape::text:
          v.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
          v.pose.position = point(m.position);
          v.scale.z = m.scale;
          v.text = m.text;
          break;
      }
      v.color.r = m.rgba[0];
      v.color.g = m.rgba[1];
      v.color.b = m.rgba[2];
      v.color.a = m.rgba[3];
      array.markers.push_back(v);
    }
    markers_.publish(array);
  }

  void log(LogLevel level, const std::string& message) override {
    switch (level) {
      case LogLevel::debug: ROS_DEBUG("%s", message.c_str()); break;
      case LogLevel::info: ROS_INFO("%s", message.c_str()); break;
      case LogLevel::warn: ROS_WARN("%s", message.c_str()); break;
      case LogLevel::error: ROS_ERROR("%s", message.c_str()); break;
    }
  }

  double now() override { return ros::Time::now().toSec(); }

 private:
  ros::Publisher trajectory_, path_, markers_;
};

/// Message callbacks: copy the fields (map data by pointer, valid during the call) and hand
/// them to the replanner. Nothing may escape a callback: an exception is logged.
class Callbacks {
 public:
  explicit Callbacks(OnlineReplanner& core) : core_(core) {}

  void occupancy_grid(const nav_msgs::OccupancyGrid::ConstPtr& m) {
    guarded("map", [&] {
      GridMessage g;
      g.type = GridMessage::Type::occupancy_grid;
      g.frame_id = m->header.frame_id;
      g.resolution = m->info.resolution;
      g.origin = vec3(m->info.origin.position);
      g.orientation = quaternion(m->info.origin.orientation);
      g.size = {static_cast<double>(m->info.width), static_cast<double>(m->info.height), 1.0};
      g.data = m->data.data();
      g.data_size = m->data.size();
      core_.on_map(g);
    });
  }

  void voxel_map(const VoxelMapConstPtr& m) {
    guarded("voxel_map", [&] {
      GridMessage g;
      g.type = GridMessage::Type::voxel_map;
      g.frame_id = m->header.frame_id;
      g.resolution = m->resolution;
      g.origin = vec3(m->origin);
      g.size = {m->dim.x, m->dim.y, m->dim.z};
      g.data = m->data.data();
      g.data_size = m->data.size();
      core_.on_map(g);
    });
  }

  void odometry(const nav_msgs::Odometry::ConstPtr& m) {
    guarded("odom", [&] {
      OdometryMessage o;
      o.frame_id = m->header.frame_id;
      o.child_frame_id = m->child_frame_id;
      o.stamp = m->header.stamp.toSec();
      o.position = vec3(m->pose.pose.position);
      o.orientation = quaternion(m->pose.pose.orientation);
      o.linear = vec3(m->twist.twist.linear);
      o.angular = vec3(m->twist.twist.angular);
      core_.on_odometry(o);
    });
  }

  void goal(const geometry_msgs::PoseStamped::ConstPtr& m) {
    guarded("goal", [&] {
      GoalMessage g;
      g.frame_id = m->header.frame_id;
      g.position = vec3(m->pose.position);
      g.orientation = quaternion(m->pose.orientation);
      core_.on_goal(g);
    });
  }

 private:
  template <class F>
  void guarded(const char* topic, F f) {
    try {
      f();
    } catch (const std::exception& e) {
      ROS_ERROR("canopy: %s message not used: %s", topic, e.what());
    }
  }
  OnlineReplanner& core_;
};

}  // namespace
}  // namespace canopy_ros

int main(int argc, char** argv) {
  ros::init(argc, argv, "canopy");
  ros::NodeHandle nh, pnh("~");
  canopy_ros::RosOutputs outputs(pnh);
  std::unique_ptr<canopy_ros::OnlineReplanner> core;
  try {
    core = std::make_unique<canopy_ros::OnlineReplanner>(canopy_ros::settings_from_parameters(pnh.getNamespace()), outputs);
  } catch (const std::exception& e) {
    ROS_FATAL("canopy: %s", e.what());
    return 2;
  }
  ROS_INFO("%s", core->describe().c_str());
  canopy_ros::Callbacks callbacks(*core);
  const ros::Subscriber subs[] = {
      nh.subscribe("map", 1, &canopy_ros::Callbacks::occupancy_grid, &callbacks),
      nh.subscribe("voxel_map", 1, &canopy_ros::Callbacks::voxel_map, &callbacks),
      nh.subscribe("odom", 10, &canopy_ros::Callbacks::odometry, &callbacks),
      nh.subscribe("goal", 5, &canopy_ros::Callbacks::goal, &callbacks),
  };
  core->start();
  ROS_INFO("canopy: ready: subscribed to %s, %s, %s, %s", subs[0].getTopic().c_str(), subs[1].getTopic().c_str(),
           subs[2].getTopic().c_str(), subs[3].getTopic().c_str());
  ros::spin();
  core->stop();
  return 0;
}
