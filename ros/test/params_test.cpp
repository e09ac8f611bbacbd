// Parameter values as mission-file YAML (the ROS side, C++17).
#include <gtest/gtest.h>

#include <limits>

#include "ros_params.hpp"

namespace canopy_ros {
namespace {

TEST(RosParameters, ValuesBecomeFlowYaml) {
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(true)), "true");
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(42)), "42");
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(0.1)), "0.10000000000000001");
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(std::numeric_limits<double>::infinity())), ".inf");
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(std::string("wall"))), "\"wall\"");
  EXPECT_EQ(yaml_text(XmlRpc::XmlRpcValue(std::string("a \"b\" \\c"))), "\"a \\\"b\\\" \\\\c\"");
  XmlRpc::XmlRpcValue list;
  list[0] = std::string("/x/forest2d.yaml");
  list[1] = 2.5;
  EXPECT_EQ(yaml_text(list), "[\"/x/forest2d.yaml\", 2.5]");
  XmlRpc::XmlRpcValue map;
  map["resolution"] = 0.5;
  map["algorithm"] = std::string("jps");
  EXPECT_EQ(yaml_text(map), "{\"algorithm\": \"jps\", \"resolution\": 0.5}");
}

TEST(RosParameters, StringsOverrideAsYamlText) {
  EXPECT_EQ(override_text(XmlRpc::XmlRpcValue(std::string("[/a/x.yaml, /b/y.yaml]"))), "[/a/x.yaml, /b/y.yaml]");
  EXPECT_EQ(override_text(XmlRpc::XmlRpcValue(std::string("wall"))), "wall");
  EXPECT_EQ(override_text(XmlRpc::XmlRpcValue(80)), "80");
}

}  // namespace
}  // namespace canopy_ros
