# Tests of the ROS 1 node (label `ros`; docs/architecture.md "ROS 1 node"):
#   canopy_ros_core_tests  C++20, no ROS needed: conversions, checks, OnlineReplanner with fake outputs
#   canopy_ros_node_tests  C++17, ROS: parameter values, and the node end to end through a ROS master
# started on a free loopback port (RUN_SERIAL: it times the first trajectory).
find_package(GTest REQUIRED)
include(GoogleTest)

# What the C++17 integration test needs from canopy (a forest map, verify_plan), compiled as C++20.
add_library(canopy_ros_test_support STATIC test_support.cpp)
target_include_directories(canopy_ros_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(canopy_ros_test_support PUBLIC canopy_ros_core PRIVATE canopy::experiments fmt::fmt)
canopy_warnings(canopy_ros_test_support)

set(canopy_ros_test_definitions
  CANOPY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CANOPY_BINARY_DIR="${PROJECT_BINARY_DIR}"
  CANOPY_REFERENCE_DIR="${CANOPY_REFERENCE_DIR}")

add_executable(canopy_ros_core_tests convert_test.cpp online_replanner_test.cpp)
target_link_libraries(canopy_ros_core_tests PRIVATE canopy_ros_core canopy_ros_test_support canopy::experiments
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(canopy_ros_core_tests PRIVATE ${canopy_ros_test_definitions})
canopy_warnings(canopy_ros_core_tests)
gtest_discover_tests(canopy_ros_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ros TIMEOUT 300)

add_executable(canopy_ros_node_tests node_test.cpp params_test.cpp)
set_target_properties(canopy_ros_node_tests PROPERTIES CXX_STANDARD 17)
target_link_libraries(canopy_ros_node_tests PRIVATE canopy_ros_adapter canopy_ros_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(canopy_ros_node_tests PRIVATE ${canopy_ros_test_definitions}
                           CANOPY_ROS_NODE_EXE="$<TARGET_FILE:canopy_ros_node>")
add_dependencies(canopy_ros_node_tests canopy_ros_node)
canopy_warnings(canopy_ros_node_tests)
gtest_discover_tests(canopy_ros_node_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS ros TIMEOUT 180 RUN_SERIAL TRUE)
