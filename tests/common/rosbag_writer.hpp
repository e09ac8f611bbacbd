#pragma once
// A tiny ROS 1 bag (format 2.0) writer for tests, written from the format specification
// (wiki.ros.org/Bags/Format/2.0), and serialisers of the two map messages canopy reads
// (planning_ros_msgs/VoxelMap, nav_msgs/OccupancyGrid) with their message definitions.
// Layout as rosbag writes it: the preamble, a bag header record padded to 4096 bytes, per
// chunk a chunk record (the connection records of connections first used in it, then message
// records; compressed by the caller's function) followed by one index data record per
// connection, then the index: every connection record and one chunk info per chunk.
#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace canopy::test {

inline void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
inline void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
inline void put_f32(std::string& s, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  put_u32(s, u);
}
inline void put_f64(std::string& s, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  put_u64(s, u);
}
inline void put_string(std::string& s, const std::string& v) {
  put_u32(s, static_cast<std::uint32_t>(v.size()));
  s += v;
}
inline std::string u32_bytes(std::uint32_t v) {
  std::string s;
  put_u32(s, v);
  return s;
}
inline std::string u64_bytes(std::uint64_t v) {
  std::string s;
  put_u64(s, v);
  return s;
}

using BagFields = std::vector<std::pair<std::string, std::string>>;

/// Header fields as a bag stores them: per field u32 length, then "name=value".
inline std::string bag_fields(const BagFields& fields) {
  std::string s;
  for (const auto& [name, value] : fields) put_string(s, name + "=" + value);
  return s;
}

inline std::string bag_record(const BagFields& fields, const std::string& data) {
  std::string s;
  put_string(s, bag_fields(fields));
  put_string(s, data);
  return s;
}

struct BagConnection {
  std::string topic, type, definition;
};

struct BagMessage {
  std::uint32_t conn = 0;  ///< index into the connections
  std::uint32_t sec = 0, nsec = 0;
  std::string data;
};

struct BagLayout {
  std::string compression = "none";
  /// Compresses a chunk's records (identity for "none").
  std::function<std::string(const std::string&)> compress = [](const std::string& s) { return s; };
  std::size_t messages_per_chunk = 0;  ///< 0: every message in one chunk
  bool indexed = true;                 ///< false: index_pos 0, as a bag that was never closed
};

inline std::string connection_record(std::uint32_t id, const BagConnection& c) {
  return bag_record({{"op", std::string(1, '\x07')}, {"conn", u32_bytes(id)}, {"topic", c.topic}},
                    bag_fields({{"topic", c.topic}, {"type", c.type}, {"md5sum", std::string(32, '0')},
                                {"message_definition", c.definition}}));
}

inline std::string write_bag(const std::vector<BagConnection>& connections, const std::vector<BagMessage>& messages,
                             const BagLayout& layout = {}) {
  const auto time_bytes = [](const BagMessage& m) { return u32_bytes(m.sec) + u32_bytes(m.nsec); };
  std::string body;
  struct ChunkInfo {
    std::uint64_t pos;
    std::string start, end;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<ChunkInfo> chunks;
  std::set<std::uint32_t> written;
  const std::size_t per_chunk = layout.messages_per_chunk ? layout.messages_per_chunk : messages.size();
  const std::uint64_t body_start = 13 + 4096;
  for (std::size_t first = 0; first < messages.size(); first += per_chunk) {
    std::string records;
    std::map<std::uint32_t, std::vector<std::pair<std::string, std::uint32_t>>> index;  // conn -> (time, offset)
    ChunkInfo info{body_start + body.size(), time_bytes(messages[first]), time_bytes(messages[first]), {}};
    for (std::size_t i = first; i < std::min(messages.size(), first + per_chunk); ++i) {
      const BagMessage& m = messages[i];
      if (written.insert(m.conn).second) records += connection_record(m.conn, connections[m.conn]);
      index[m.conn].emplace_back(time_bytes(m), static_cast<std::uint32_t>(records.size()));
      records += bag_record({{"op", std::string(1, '\x02')}, {"conn", u32_bytes(m.conn)}, {"time", time_bytes(m)}}, m.data);
      ++info.counts[m.conn];
      info.end = time_bytes(m);
    }
    body += bag_record({{"op", std::string(1, '\x05')}, {"compression", layout.compression},
                        {"size", u32_bytes(static_cast<std::uint32_t>(records.size()))}},
                       layout.compress(records));
    for (const auto& [conn, entries] : index) {
      std::string data;
      for (const auto& [t, offset] : entries) data += t + u32_bytes(offset);
      body += bag_record({{"op", std::string(1, '\x04')}, {"ver", u32_bytes(1)}, {"conn", u32_bytes(conn)},
                          {"count", u32_bytes(static_cast<std::uint32_t>(entries.size()))}},
                         data);
    }
    chunks.push_back(std::move(info));
  }
  std::string index_section;
  if (layout.indexed) {
    for (std::uint32_t id = 0; id < connections.size(); ++id) index_section += connection_record(id, connections[id]);
    for (const ChunkInfo& c : chunks) {
      std::string data;
      for (const auto& [conn, count] : c.counts) data += u32_bytes(conn) + u32_bytes(count);
      index_section += bag_record({{"op", std::string(1, '\x06')}, {"ver", u32_bytes(1)}, {"chunk_pos", u64_bytes(c.pos)},
                                   {"start_time", c.start}, {"end_time", c.end},
                                   {"count", u32_bytes(static_cast<std::uint32_t>(c.counts.size()))}},
                                  data);
    }
  }
  const std::uint64_t index_pos = layout.indexed ? body_start + body.size() : 0;
  const std::string header_fields =
      bag_fields({{"op", std::string(1, '\x03')}, {"index_pos", u64_bytes(index_pos)},
                  {"conn_count", u32_bytes(layout.indexed ? static_cast<std::uint32_t>(connections.size()) : 0)},
                  {"chunk_count", u32_bytes(layout.indexed ? static_cast<std::uint32_t>(chunks.size()) : 0)}});
  std::string header;
  put_string(header, header_fields);
  put_string(header, std::string(4096 - 8 - header_fields.size(), ' '));  // padded to 4096 bytes
  return "#ROSBAG V2.0\n" + header + body + index_section;
}

// ---------------------------------------------------------------------------------------------
// Map messages

inline const std::string kHeaderDefinition = "uint32 seq\ntime stamp\nstring frame_id\n";
inline const std::string kPointDefinition = "float64 x\nfloat64 y\nfloat64 z\n";
inline const std::string kSeparator = "\n================================================================================\n";

/// planning_ros_msgs/VoxelMap as the method's authors define it (fields from their message).
inline const std::string kVoxelMapDefinition =
    "std_msgs/Header header\n# Resolution\nfloat32 resolution\ngeometry_msgs/Point origin\ngeometry_msgs/Point dim\n"
    "# x fastest\nint8[] data\n" + kSeparator + "MSG: std_msgs/Header\n" + kHeaderDefinition + kSeparator +
    "MSG: geometry_msgs/Point\n" + kPointDefinition;

/// nav_msgs/OccupancyGrid, written with the short names a .msg file may use (Header, and Point /
/// Quaternion inside geometry_msgs/Pose).
inline const std::string kOccupancyGridDefinition =
    "Header header\nnav_msgs/MapMetaData info\nint8[] data\n" + kSeparator + "MSG: std_msgs/Header\n" +
    kHeaderDefinition + kSeparator +
    "MSG: nav_msgs/MapMetaData\ntime map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\n"
    "geometry_msgs/Pose origin\n" + kSeparator + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" +
    kSeparator + "MSG: geometry_msgs/Point\n" + kPointDefinition + kSeparator +
    "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";

inline void put_header(std::string& s, std::uint32_t seq, const std::string& frame = "map") {
  put_u32(s, seq);
  put_u32(s, 100 + seq);  // stamp
  put_u32(s, 0);
  put_string(s, frame);
}

inline std::string int8_bytes(const std::vector<int>& values) {
  std::string s;
  for (int v : values) s += static_cast<char>(static_cast<std::int8_t>(v));
  return s;
}

inline std::string voxel_map_message(float resolution, std::array<double, 3> origin, std::array<double, 3> dim,
                                     const std::vector<int>& data, std::uint32_t seq = 0) {
  std::string s;
  put_header(s, seq);
  put_f32(s, resolution);
  for (double v : origin) put_f64(s, v);
  for (double v : dim) put_f64(s, v);
  put_string(s, int8_bytes(data));
  return s;
}

inline std::string occupancy_grid_message(float resolution, std::uint32_t width, std::uint32_t height,
                                          std::array<double, 3> position, std::array<double, 4> orientation,
                                          const std::vector<int>& data) {
  std::string s;
  put_header(s, 0);
  put_u32(s, 7);  // map_load_time
  put_u32(s, 0);
  put_f32(s, resolution);
  put_u32(s, width);
  put_u32(s, height);
  for (double v : position) put_f64(s, v);
  for (double v : orientation) put_f64(s, v);
  put_string(s, int8_bytes(data));
  return s;
}

/// A bag with one VoxelMap message on /voxel_map.
inline std::string voxel_map_bag(float resolution, std::array<double, 3> origin, std::array<double, 3> dim,
                                 const std::vector<int>& data, const BagLayout& layout = {}) {
  return write_bag({{"/voxel_map", "planning_ros_msgs/VoxelMap", kVoxelMapDefinition}},
                   {{0, 1, 0, voxel_map_message(resolution, origin, dim, data)}}, layout);
}

}  // namespace canopy::test
