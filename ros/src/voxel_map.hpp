#pragma once
/// @file planning_ros_msgs/VoxelMap, the map message of the authors' planner (their bags in
/// ../shared/data/reference use it). No Debian package ships it, so the type is declared here
/// through roscpp's message traits: same name, same fields, same MD5 sum as the original, so
/// the node subscribes to their publishers and to `rosbag play` of their bags. C++17 (ROS side).
///
///   std_msgs/Header header
///   float32 resolution
///   geometry_msgs/Point origin   # corner of cell (0, 0, 0)
///   geometry_msgs/Point dim      # cells per axis (whole numbers sent as float64)
///   int8[] data                  # x-fastest: -1 unknown, 0 free, 100 occupied
#include <geometry_msgs/Point.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <std_msgs/Header.h>

#include <cstdint>
#include <string>
#include <vector>

namespace canopy_ros {

struct VoxelMap {
  std_msgs::Header header;
  float resolution = 0;
  geometry_msgs::Point origin;
  geometry_msgs::Point dim;
  std::vector<std::int8_t> data;
};
using VoxelMapConstPtr = boost::shared_ptr<const VoxelMap>;

}  // namespace canopy_ros

namespace ros {
namespace message_traits {

template <>
struct IsMessage<canopy_ros::VoxelMap> : TrueType {};
template <>
struct IsMessage<const canopy_ros::VoxelMap> : TrueType {};
template <>
struct HasHeader<canopy_ros::VoxelMap> : TrueType {};
template <>
struct HasHeader<const canopy_ros::VoxelMap> : TrueType {};

template <>
struct MD5Sum<canopy_ros::VoxelMap> {
  // md5 of "<Header md5> header\nfloat32 resolution\n<Point md5> origin\n<Point md5> dim\nint8[] data",
  // as genmsg computes it; equal to the sum recorded in the authors' bags.
  static const char* value() { return "eeca629da3ab94bd4d5c6829f485266b"; }
  static const char* value(const canopy_ros::VoxelMap&) { return value(); }
};

template <>
struct DataType<canopy_ros::VoxelMap> {
  static const char* value() { return "planning_ros_msgs/VoxelMap"; }
  static const char* value(const canopy_ros::VoxelMap&) { return value(); }
};

template <>
struct Definition<canopy_ros::VoxelMap> {
  static const char* value() {
    static const std::string text = [] {
      const std::string rule(80, '=');
      return std::string("std_msgs/Header header\nfloat32 resolution\ngeometry_msgs/Point origin\n"
                         "geometry_msgs/Point dim\nint8[] data\n\n") +
             rule + "\nMSG: std_msgs/Header\n" + Definition<std_msgs::Header>::value() + "\n" + rule +
             "\nMSG: geometry_msgs/Point\n" + Definition<geometry_msgs::Point>::value();
    }();
    return text.c_str();
  }
  static const char* value(const canopy_ros::VoxelMap&) { return value(); }
};

}  // namespace message_traits

namespace serialization {

template <>
struct Serializer<canopy_ros::VoxelMap> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header);
    stream.next(m.resolution);
    stream.next(m.origin);
    stream.next(m.dim);
    stream.next(m.data);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

}  // namespace serialization
}  // namespace ros
