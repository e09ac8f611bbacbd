// Maps in ROS 1 bags: the authors' reference bags against their YAML twin, and small bags
// written here from the format specification (tests/common/rosbag_writer.hpp): compression,
// both message types, message selection by time and topic, decoding by the definition the
// bag carries, and rejection of every truncation and of malformed content.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "canopy/map/io.hpp"
#include "common/rosbag_compress.hpp"
#include "common/rosbag_writer.hpp"

namespace canopy {
namespace {

namespace fs = std::filesystem;
using namespace canopy::test;
using testing::HasSubstr;

std::string ref(const char* name) { return std::string(CANOPY_REFERENCE_DIR) + "/" + name; }

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / fmt::format("canopy_map_rosbag_{}", ::getpid());
  fs::create_directories(d);
  return d;
}

/// nx x ny x nz cells: occupied where (x + 2y + z) % 3 == 0, the last cell of each layer unknown, else free.
std::vector<int> pattern(int nx, int ny, int nz = 1) {
  std::vector<int> v;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) v.push_back(x == nx - 1 && y == ny - 1 ? -1 : (x + 2 * y + z) % 3 == 0 ? 100 : 0);
  return v;
}

void expect_cells(const OccupancyGrid& g, const std::vector<int>& values) {
  ASSERT_EQ(g.num_cells(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Cell want = values[i] == 100 ? Cell::occupied : values[i] == -1 ? Cell::unknown : Cell::free;
    ASSERT_EQ(static_cast<Cell>(g.cells()[i]), want) << "cell " << i;
  }
}

FormatError format_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no FormatError";
  return FormatError("", "", "");
}

// ---------------------------------------------------------------------------------------------
// The authors' bags

TEST(ReferenceBags, TreesBagEqualsItsYaml) {
  const std::string bag = ref("trees_dispersion_0.6.bag"), yaml = ref("trees_dispersion_0.6.yaml");
  if (!fs::exists(bag) || !fs::exists(yaml)) GTEST_SKIP() << "reference files absent: " << bag << ", " << yaml;
  const MapData b = load_map(bag), y = load_map(yaml);
  EXPECT_EQ(b.kind, "rosbag");
  EXPECT_EQ(b.topic, "/voxel_map");
  EXPECT_EQ(b.message_type, "planning_ros_msgs/VoxelMap");
  ASSERT_EQ(b.grid.dim(), 2);
  EXPECT_EQ(b.grid.size(), y.grid.size());
  EXPECT_EQ(b.grid.resolution(), y.grid.resolution());  // float32 0.05 read as 0.05
  EXPECT_EQ(b.grid.origin(), y.grid.origin());
  EXPECT_TRUE(b.grid.cells() == y.grid.cells()) << "cells differ";
  EXPECT_FALSE(b.start.has_value());  // a VoxelMap names no start or goal
}

TEST(ReferenceBags, Test2dLoads) {
  const std::string bag = ref("test2d.bag");
  if (!fs::exists(bag)) GTEST_SKIP() << "reference file absent: " << bag;
  const MapData m = load_map(bag);
  EXPECT_EQ(m.topic, "/fla/voxel_map");
  ASSERT_EQ(m.grid.dim(), 2);  // dim.z = 1 (origin z 0.6: the height of the slice)
  EXPECT_EQ(m.grid.size()[0], 249);
  EXPECT_EQ(m.grid.size()[1], 299);
  EXPECT_EQ(m.grid.resolution(), 0.1);
  EXPECT_EQ(m.grid.origin()[0], -1);
  EXPECT_EQ(m.grid.origin()[1], -20);
  EXPECT_GT(m.grid.occupied_fraction(), 0.01);
  MapReadOptions o;
  o.topic = "/fla/voxel_map";
  EXPECT_EQ(load_map(bag, o).grid.cells(), m.grid.cells());
  o.topic = "/voxel_map";
  const FormatError e = format_error([&] { (void)load_map(bag, o); });
  EXPECT_EQ(e.field(), "topic");
  EXPECT_THAT(e.what(), HasSubstr("/fla/voxel_map (planning_ros_msgs/VoxelMap)"));
}

// ---------------------------------------------------------------------------------------------
// Small bags

TEST(Rosbag, VoxelMap2dEveryCompression) {
  const std::vector<int> cells = pattern(5, 3);
  for (const char* c : {"none", "bz2", "lz4"}) {
    const std::string bytes = voxel_map_bag(0.25f, {1.5, -2, 0.6}, {5, 3, 1}, cells, compressed_layout(c));
    const MapData m = parse_rosbag_map(bytes, "small.bag");
    EXPECT_EQ(m.kind, "rosbag") << c;
    ASSERT_EQ(m.grid.dim(), 2) << c;
    EXPECT_EQ(m.grid.size(), (CellIndex{5, 3, 1})) << c;
    EXPECT_EQ(m.grid.resolution(), 0.25) << c;
    EXPECT_EQ(m.grid.origin(), (VecX(2) << 1.5, -2).finished()) << c;
    expect_cells(m.grid, cells);
  }
}

TEST(Rosbag, VoxelMap3dAndDimZeroIs2d) {
  const std::vector<int> cells = pattern(4, 3, 2);
  const MapData m = parse_rosbag_map(voxel_map_bag(0.5f, {0, 0, 1}, {4, 3, 2}, cells), "3d.bag");
  ASSERT_EQ(m.grid.dim(), 3);
  EXPECT_EQ(m.grid.size(), (CellIndex{4, 3, 2}));
  EXPECT_EQ(m.grid.origin()[2], 1);
  expect_cells(m.grid, cells);
  EXPECT_EQ(parse_rosbag_map(voxel_map_bag(0.5f, {0, 0, 0}, {4, 3, 0}, pattern(4, 3)), "flat.bag").grid.dim(), 2);
}

TEST(Rosbag, ReadsAFileThroughLoadMap) {
  const fs::path p = temp_dir() / "m.bag";
  std::ofstream(p, std::ios::binary) << voxel_map_bag(0.1f, {0, 0, 0}, {5, 3, 1}, pattern(5, 3), compressed_layout("lz4"));
  const MapData m = load_map(p.string());
  EXPECT_EQ(m.kind, "rosbag");
  expect_cells(m.grid, pattern(5, 3));
  EXPECT_EQ(read_rosbag_map(p.string()).grid.cells(), m.grid.cells());
}

TEST(Rosbag, OccupancyGrid) {
  // Row-major, x fastest: -1 unknown; 0..100 occupancy read as map_server does (> 65 occupied,
  // < 19.6 free, otherwise unknown).
  const std::vector<int> values = {0, 100, -1, 19, 20, 65, 66, 50};
  const std::vector<Cell> want = {Cell::free,    Cell::occupied, Cell::unknown,  Cell::free,
                                  Cell::unknown, Cell::unknown,  Cell::occupied, Cell::unknown};
  const auto bag = [&](std::array<double, 4> q, std::uint32_t w = 4, std::uint32_t h = 2) {
    return write_bag({{"/map", "nav_msgs/OccupancyGrid", kOccupancyGridDefinition}},
                     {{0, 5, 0, occupancy_grid_message(0.05f, w, h, {-3, 4.5, 0}, q, values)}});
  };
  const MapData m = parse_rosbag_map(bag({0, 0, 0, 1}), "grid.bag");
  EXPECT_EQ(m.message_type, "nav_msgs/OccupancyGrid");
  ASSERT_EQ(m.grid.dim(), 2);
  EXPECT_EQ(m.grid.size(), (CellIndex{4, 2, 1}));
  EXPECT_EQ(m.grid.resolution(), 0.05);
  EXPECT_EQ(m.grid.origin(), (VecX(2) << -3, 4.5).finished());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(static_cast<Cell>(m.grid.cells()[i]), want[i]) << i;
  // A default-constructed orientation (all zero) reads as the identity; a rotation is refused.
  EXPECT_NO_THROW(parse_rosbag_map(bag({0, 0, 0, 0}), "grid.bag"));
  FormatError e = format_error([&] { (void)parse_rosbag_map(bag({0, 0, 0.7071, 0.7071}), "grid.bag"); });
  EXPECT_EQ(e.field(), "/map: info.origin.orientation");
  EXPECT_THAT(e.problem(), HasSubstr("not the identity"));
  e = format_error([&] { (void)parse_rosbag_map(bag({0, 0, 0, 1}, 3, 2), "grid.bag"); });
  EXPECT_EQ(e.field(), "/map: data");
  EXPECT_THAT(e.problem(), HasSubstr("has 8 values, info.width x info.height 3 x 2 needs 6"));
}

TEST(Rosbag, FirstMapMessageByTimeOrTopic) {
  // Three messages, in file order: a VoxelMap at t = 9 s, an OccupancyGrid at t = 3 s, and a
  // VoxelMap at t = 3 s (the same time, later in the file), over two chunks.
  const std::string grid = occupancy_grid_message(1.0f, 2, 1, {0, 0, 0}, {0, 0, 0, 1}, {100, 100});
  const std::vector<BagConnection> conns = {{"/voxel_map", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition},
                                            {"/map", "nav_msgs/OccupancyGrid", kOccupancyGridDefinition},
                                            {"/imu", "sensor_msgs/Imu", "float64 x\n"}};
  std::string imu;
  put_f64(imu, 1.0);
  const std::vector<BagMessage> msgs = {{2, 1, 0, imu},
                                        {0, 9, 0, voxel_map_message(1.0f, {0, 0, 0}, {2, 1, 1}, {0, 0})},
                                        {1, 3, 0, grid},
                                        {0, 3, 0, voxel_map_message(1.0f, {0, 0, 0}, {2, 1, 1}, {-1, -1})}};
  BagLayout l;
  l.messages_per_chunk = 2;
  const std::string bytes = write_bag(conns, msgs, l);
  EXPECT_EQ(parse_rosbag_map(bytes, "b.bag").topic, "/map");
  const MapData v = parse_rosbag_map(bytes, "b.bag", "/voxel_map");
  EXPECT_EQ(v.grid.unknown_fraction(), 1);  // the earliest message on the topic (t = 3 s)
  const FormatError e = format_error([&] { (void)parse_rosbag_map(bytes, "b.bag", "/imu"); });
  EXPECT_EQ(e.field(), "topic");
  EXPECT_THAT(e.problem(), HasSubstr("'/imu' carries sensor_msgs/Imu, not a map"));
  EXPECT_THAT(e.problem(), HasSubstr("map topics: /map, /voxel_map"));
  // The same without the index (a bag that was never closed): every chunk is read.
  l.indexed = false;
  EXPECT_EQ(parse_rosbag_map(write_bag(conns, msgs, l), "b.bag").topic, "/map");
}

TEST(Rosbag, NoMapMessageListsTheTopics) {
  std::string imu;
  put_f64(imu, 1.0);
  const std::string bytes =
      write_bag({{"/imu", "sensor_msgs/Imu", "float64 x\n"}, {"/tf", "tf2_msgs/TFMessage", "float64 x\n"}},
                {{0, 1, 0, imu}, {1, 1, 0, imu}});
  FormatError e = format_error([&] { (void)parse_rosbag_map(bytes, "nomap.bag"); });
  EXPECT_EQ(e.field(), "");
  EXPECT_THAT(e.problem(), HasSubstr("no map message (planning_ros_msgs/VoxelMap or nav_msgs/OccupancyGrid) in the bag"));
  EXPECT_THAT(e.problem(), HasSubstr("its topics: /imu (sensor_msgs/Imu), /tf (tf2_msgs/TFMessage)"));
  e = format_error([&] { (void)parse_rosbag_map(bytes, "nomap.bag", "/nope"); });
  EXPECT_EQ(e.field(), "topic");
  EXPECT_THAT(e.problem(), HasSubstr("no topic '/nope' in the bag"));
  e = format_error([&] { (void)parse_rosbag_map(write_bag({}, {}), "empty.bag"); });
  EXPECT_THAT(e.problem(), HasSubstr("its topics: none"));
}

TEST(Rosbag, DecodesByTheDefinitionInTheBag) {
  // A VoxelMap variant with extra fields (a string, a fixed array, an array of messages) and
  // float64 resolution: the reader follows the definition the connection record carries.
  const std::string def = "Header header\nstring note\nfloat64 resolution\nint32[2] pad\ngeometry_msgs/Point origin\n"
                          "geometry_msgs/Point[] marks\ngeometry_msgs/Point dim\nint8[] data\nint8 CONSTANT=5 # a # b\n" +
                          kSeparator + "MSG: std_msgs/Header\n" + kHeaderDefinition + kSeparator + "MSG: geometry_msgs/Point\n" +
                          kPointDefinition;
  std::string msg;
  put_header(msg, 0);
  put_string(msg, "hello");
  put_f64(msg, 0.3);
  put_u32(msg, 1);
  put_u32(msg, 2);
  for (double v : {1.0, 2.0, 3.0}) put_f64(msg, v);  // origin
  put_u32(msg, 2);                                    // two marks
  for (int i = 0; i < 6; ++i) put_f64(msg, 99);
  for (double v : {2.0, 1.0, 1.0}) put_f64(msg, v);  // dim
  put_string(msg, int8_bytes({100, 0}));
  const MapData m = parse_rosbag_map(write_bag({{"/v", "planning_ros_msgs/VoxelMap", def}}, {{0, 0, 0, msg}}), "v.bag");
  EXPECT_EQ(m.grid.resolution(), 0.3);
  EXPECT_EQ(m.grid.origin(), (VecX(2) << 1, 2).finished());
  expect_cells(m.grid, {100, 0});
  // The same bytes under the plain definition do not match it.
  const FormatError e = format_error(
      [&] { (void)parse_rosbag_map(write_bag({{"/v", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition}}, {{0, 0, 0, msg}}), "v.bag"); });
  EXPECT_EQ(e.file(), "v.bag");
}

TEST(Rosbag, EveryTruncationIsAFormatError) {
  for (const char* c : {"none", "bz2", "lz4"}) {
    const std::string bytes = voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, pattern(5, 3), compressed_layout(c));
    ASSERT_NO_THROW(parse_rosbag_map(bytes, "t.bag"));
    for (std::size_t n = 0; n < bytes.size(); ++n)
      EXPECT_THROW(parse_rosbag_map(bytes.substr(0, n), "t.bag"), FormatError) << c << ": " << n << " of " << bytes.size() << " bytes";
  }
  // Through load_map (a file): the preamble alone, a cut chunk.
  const std::string bytes = voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, pattern(5, 3));
  const fs::path p = temp_dir() / "cut.bag";
  for (std::size_t n : {std::size_t{11}, std::size_t{13}, std::size_t{5000}, bytes.size() - 1}) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes.substr(0, n);
    const FormatError e = format_error([&] { (void)load_map(p.string()); });
    EXPECT_EQ(e.file(), p.string()) << n;
  }
}

TEST(Rosbag, RejectsMalformedBags) {
  const std::vector<int> cells = pattern(5, 3);
  const auto rejects = [](const std::string& bytes, const std::string& field, const std::string& problem) {
    const FormatError e = format_error([&] { (void)parse_rosbag_map(bytes, "bad.bag"); });
    EXPECT_EQ(e.file(), "bad.bag");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_THAT(e.problem(), HasSubstr(problem)) << e.what();
  };
  const std::string good = voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, cells);
  rejects("#ROSBAG V1.2\n" + good.substr(13), "version", "ROS bag version '1.2' is not supported (only 2.0)");
  rejects("#ROSBAG Vx", "version", "not supported");
  rejects("#ROSBAG V2", "magic", "truncated");
  BagLayout zstd;
  zstd.compression = "zstd";
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, cells, zstd), "record at byte 4109 (chunk)",
          "compression 'zstd' is not supported (none, bz2, lz4)");
  BagLayout wrong;
  wrong.compression = "bz2";  // says bz2, holds plain records
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, cells, wrong), "record at byte 4109 (chunk)", "bz2 data is corrupt");
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, pattern(5, 2)), "/voxel_map: data", "has 10 values, dim 5 x 3 needs 15");
  rejects(voxel_map_bag(std::nanf(""), {0, 0, 0}, {5, 3, 1}, cells), "/voxel_map: resolution", "must be finite, got nan");
  rejects(voxel_map_bag(0.0f, {0, 0, 0}, {5, 3, 1}, cells), "/voxel_map: resolution", "must be positive, got 0");
  rejects(voxel_map_bag(-1.0f, {0, 0, 0}, {5, 3, 1}, cells), "/voxel_map: resolution", "must be positive, got -1");
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {5.5, 3, 1}, cells), "/voxel_map: dim.x", "must be a whole number");
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {1e8, 1e8, 1}, cells), "/voxel_map: dim", "cells is too many");
  // A huge size with a few bytes: refused by counting the data, not by allocating.
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {60000, 60000, 1}, cells), "/voxel_map: data", "has 15 values");
  rejects(voxel_map_bag(0.25f, {0, 0, 0}, {5, 3, 1}, {0, 0, 0, 0, 0, 0, 0, 50, 0, 0, 0, 0, 0, 0, 0}), "/voxel_map: data[7]",
          "value 50 is out of range");
  rejects(voxel_map_bag(0.25f, {0, std::nan(""), 0}, {5, 3, 1}, cells), "/voxel_map: origin.y", "must be finite");
  // Definitions that do not fit: data of another type, a missing field, an unknown type.
  const auto with_definition = [&](const std::string& def) {
    return write_bag({{"/voxel_map", "planning_ros_msgs/VoxelMap", def}},
                     {{0, 0, 0, voxel_map_message(0.25f, {0, 0, 0}, {5, 3, 1}, cells)}});
  };
  std::string def = kVoxelMapDefinition;
  def.replace(def.find("int8[] data"), 11, "uint8[] data");
  rejects(with_definition(def), "/voxel_map: data", "must be int8[], is uint8[]");
  def = kVoxelMapDefinition;
  def.replace(def.find("float32 resolution"), 18, "float32 res");
  rejects(with_definition(def), "/voxel_map: resolution", "missing");
  def = kVoxelMapDefinition;
  def.replace(def.find("MSG: geometry_msgs/Point"), 24, "MSG: geometry_msgs/Pt");
  rejects(with_definition(def), "/voxel_map", "type geometry_msgs/Point is not defined");
  rejects(with_definition("planning_ros_msgs/VoxelMap inner\n"), "/voxel_map", "contains itself");
  rejects(with_definition(""), "/voxel_map", "has no message_definition");
  // The copies of a connection (in its chunk, in the index) must agree, and so must the topic
  // of a connection record's header and data.
  const std::string two = write_bag({{"/a", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition}},
                                    {{0, 0, 0, voxel_map_message(0.25f, {0, 0, 0}, {5, 3, 1}, cells)}});
  // "topic=/a" stands in the chunk's connection record (header, data), then in the index's.
  std::string renamed = two;
  renamed.replace(renamed.find("topic=/a"), 8, "topic=/b");
  rejects(renamed, "chunk at byte 4109: record at byte 0 (connection)", "topic '/a' in its data, '/b' in its header");
  renamed.replace(renamed.find("topic=/a"), 8, "topic=/b");
  rejects(renamed, "chunk at byte 4109: record at byte 0 (connection)",
          "connection 0 was recorded before as /a (planning_ros_msgs/VoxelMap), now as /b");
}

TEST(Rosbag, SkipsChunksTheIndexShowsWithoutMaps) {
  // Chunk 1 holds only /imu and is damaged (unknown compression); the index lists its
  // connections, so the reader never opens it. Without the index it must.
  std::string imu;
  put_f64(imu, 1.0);
  const std::vector<BagConnection> conns = {{"/imu", "sensor_msgs/Imu", "float64 x\n"},
                                            {"/voxel_map", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition}};
  BagLayout l;
  l.messages_per_chunk = 1;
  std::string bytes = write_bag(conns, {{0, 1, 0, imu}, {1, 2, 0, voxel_map_message(1.0f, {0, 0, 0}, {1, 1, 1}, {100})}}, l);
  const std::size_t at = bytes.find("compression=none");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 16, "compression=zzzz");
  EXPECT_EQ(parse_rosbag_map(bytes, "skip.bag").grid.occupied_fraction(), 1);
  // A chunk that is read must hold what its chunk info counts (else the index could hide maps
  // from a read by topic): one chunk, its info counting 2 messages on the map connection.
  l.messages_per_chunk = 0;
  std::string lying = write_bag(conns, {{0, 1, 0, imu}, {1, 2, 0, voxel_map_message(1.0f, {0, 0, 0}, {1, 1, 1}, {100})}}, l);
  const std::string counts = u32_bytes(0) + u32_bytes(1) + u32_bytes(1) + u32_bytes(1);  // the chunk info's data
  ASSERT_EQ(lying.compare(lying.size() - 16, 16, counts), 0);
  lying.replace(lying.size() - 4, 4, u32_bytes(2));
  const FormatError e = format_error([&] { (void)parse_rosbag_map(lying, "lying.bag"); });
  EXPECT_EQ(e.problem(), "holds messages per connection {0: 1, 1: 1}, its chunk info in the index says {0: 1, 1: 2}");
}

TEST(Rosbag, TopicOnlyForBags) {
  const fs::path p = temp_dir() / "m.yaml";
  std::ofstream(p) << "- origin: [0, 0]\n- dim: [1, 1]\n- resolution: 1\n- data: [0]\n";
  MapReadOptions o;
  o.topic = "/map";
  const FormatError e = format_error([&] { (void)load_map(p.string(), o); });
  EXPECT_THAT(e.problem(), HasSubstr("a topic ('/map') was given, but the file is not a ROS bag"));
}

}  // namespace
}  // namespace canopy
