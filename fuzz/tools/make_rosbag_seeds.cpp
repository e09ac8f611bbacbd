// Writes the seed corpus of rosbag_fuzz (fuzz/corpus/rosbag/) with the test bag writer
// (tests/common/rosbag_writer.hpp): small bags of each message type and compression, several
// messages and chunks, an unindexed bag, a bag without a map. Usage: canopy_make_rosbag_seeds OUT_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/rosbag_compress.hpp"
#include "common/rosbag_writer.hpp"

using namespace canopy::test;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const auto write = [&](const char* name, const std::string& bytes) { std::ofstream(dir / name, std::ios::binary) << bytes; };
  const std::vector<int> cells = {100, 0, 0, -1, 0, 100, 0, 0, 0, 100, 0, -1};
  write("voxel2d_none.bag", voxel_map_bag(0.25f, {0, 0, 0.6}, {4, 3, 1}, cells));
  write("voxel3d_none.bag", voxel_map_bag(0.5f, {-1, -1, 0}, {3, 2, 2}, cells));
  write("voxel2d_bz2.bag", voxel_map_bag(0.1f, {0, 0, 0}, {4, 3, 1}, cells, compressed_layout("bz2")));
  write("voxel2d_lz4.bag", voxel_map_bag(0.1f, {0, 0, 0}, {4, 3, 1}, cells, compressed_layout("lz4")));
  const std::vector<BagConnection> conns = {{"/map", "nav_msgs/OccupancyGrid", kOccupancyGridDefinition},
                                            {"/voxel_map", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition},
                                            {"/imu", "sensor_msgs/Imu", "float64 x\n"}};
  const std::string grid = occupancy_grid_message(0.05f, 4, 3, {1, 2, 0}, {0, 0, 0, 1}, {0, 100, -1, 50, 70, 10, 0, 0, 0, 0, 0, 0});
  std::string imu;
  put_f64(imu, 9.81);
  write("grid.bag", write_bag({conns[0]}, {{0, 1, 0, grid}}));
  BagLayout two_chunks;
  two_chunks.messages_per_chunk = 2;
  const std::vector<BagMessage> msgs = {{2, 1, 0, imu}, {1, 5, 0, voxel_map_message(1.0f, {0, 0, 0}, {4, 3, 1}, cells)}, {0, 3, 0, grid}};
  write("three_topics.bag", write_bag(conns, msgs, two_chunks));
  BagLayout unindexed;
  unindexed.indexed = false;
  write("unindexed.bag", write_bag(conns, msgs, unindexed));
  write("nomap.bag", write_bag({conns[2]}, {{0, 1, 0, imu}}));
  return 0;
}
