// libFuzzer target: canopy::parse_rosbag_map (maps in ROS 1 bags: the container, chunk
// decompression, message definitions, VoxelMap / OccupancyGrid contents). An accepted map must
// be a consistent grid, and reading the bag again for the topic it came from must give the
// same map (the first map message of the bag is the first on its topic).
#include <cmath>
#include <cstdint>
#include <string>

#include "canopy/map/io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto m = canopy_fuzz::accepted(data, size, [](const std::string& bytes) { return canopy::parse_rosbag_map(bytes, "fuzz.bag"); });
  if (!m) return 0;
  const canopy::OccupancyGrid& g = m->grid;
  const auto& s = g.size();
  if ((g.dim() != 2 && g.dim() != 3) || (g.dim() == 2 && s[2] != 1) || s[0] < 1 || s[1] < 1 || s[2] < 1 ||
      g.num_cells() != static_cast<std::size_t>(s[0]) * s[1] * s[2])
    canopy_fuzz::property_failed("parse_rosbag_map", "grid of inconsistent size");
  if (!(g.resolution() > 0) || !std::isfinite(g.resolution()) || !g.origin().allFinite() || g.origin().size() != g.dim())
    canopy_fuzz::property_failed("parse_rosbag_map", "bad resolution or origin");
  for (auto c : g.cells())
    if (c > 2) canopy_fuzz::property_failed("parse_rosbag_map", "cell value outside Cell");
  if (m->kind != "rosbag" || (m->message_type != "planning_ros_msgs/VoxelMap" && m->message_type != "nav_msgs/OccupancyGrid"))
    canopy_fuzz::property_failed("parse_rosbag_map", "kind or message type");
  const auto again = canopy_fuzz::accepted(data, size, [&](const std::string& bytes) { return canopy::parse_rosbag_map(bytes, "fuzz.bag", m->topic); });
  if (!again || again->grid.cells() != g.cells() || again->grid.size() != s || again->topic != m->topic)
    canopy_fuzz::property_failed("parse_rosbag_map", "the map's own topic gives another map");
  return 0;
}
