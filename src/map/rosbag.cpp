// Maps in ROS 1 bags (io.hpp: read_rosbag_map), written from the bag format 2.0 specification
// (wiki.ros.org/Bags/Format/2.0): "#ROSBAG V2.0\n", then records of
//   u32 header_len, header (fields: u32 len, "name=value"), u32 data_len, data
// with the field op naming the record: 0x03 bag header (index_pos, conn_count, chunk_count),
// 0x05 chunk (compression, size; data = connection and message records), 0x07 connection
// (conn, topic; data = fields topic, type, md5sum, message_definition), 0x02 message data
// (conn, time), 0x04 index data, 0x06 chunk info (the index at index_pos lists every connection
// and, per chunk, which connections it holds). Why our own reader and not librosbag:
// docs/architecture.md ("Maps: inflation, worlds, readers").
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "canopy/map/io.hpp"
#include "decompress.hpp"
#include "ros_message.hpp"

namespace canopy {

using namespace map_detail;

namespace {

constexpr const char* kVoxelMap = "planning_ros_msgs/VoxelMap";
constexpr const char* kOccupancyGrid = "nav_msgs/OccupancyGrid";
constexpr const char* kMapTypes = "planning_ros_msgs/VoxelMap or nav_msgs/OccupancyGrid";

bool is_map_type(const std::string& type) { return type == kVoxelMap || type == kOccupancyGrid; }

std::uint32_t le32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t le64(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

/// "name=value" fields of a record header or of a connection record's data.
struct Fields {
  std::map<std::string, std::string> values;

  Fields(const std::string& bytes, const std::string& file, const std::string& where) {
    std::size_t pos = 0;
    while (pos < bytes.size()) {
      if (bytes.size() - pos < 4) throw FormatError(file, where, "header ends inside a field length");
      const std::uint32_t len = le32(bytes.data() + pos);
      pos += 4;
      if (len > bytes.size() - pos)
        throw FormatError(file, where, fmt::format("header field of {} bytes runs past the header's end", len));
      const std::string field = bytes.substr(pos, len);
      pos += len;
      const std::size_t eq = field.find('=');
      if (eq == std::string::npos) throw FormatError(file, where, "header field without '='");
      if (!values.emplace(field.substr(0, eq), field.substr(eq + 1)).second)
        throw FormatError(file, where, fmt::format("header field '{}' given twice", field.substr(0, eq)));
    }
  }
  const std::string* find(const std::string& name) const {
    const auto it = values.find(name);
    return it == values.end() ? nullptr : &it->second;
  }
};

/// Receive time of a message: (sec, nsec) as written.
using BagTime = std::pair<std::uint32_t, std::uint32_t>;

struct Record {
  std::uint64_t at = 0;  ///< offset of the record
  std::string where;     ///< "record at byte N" (inside a chunk: "chunk at byte C: record at byte N")
  std::uint8_t op = 0;
  Fields header;
  std::uint64_t data_at = 0;
  std::uint32_t data_len = 0;
  std::uint64_t end() const { return data_at + data_len; }

  const std::string& field(const std::string& file, const std::string& name) const {
    const std::string* v = header.find(name);
    if (!v) throw FormatError(file, where, fmt::format("header field '{}' missing", name));
    return *v;
  }
  const std::string& sized(const std::string& file, const std::string& name, std::size_t size) const {
    const std::string& v = field(file, name);
    if (v.size() != size)
      throw FormatError(file, where, fmt::format("header field '{}' has {} bytes, must have {}", name, v.size(), size));
    return v;
  }
  std::uint32_t u32(const std::string& file, const std::string& name) const { return le32(sized(file, name, 4).data()); }
  std::uint64_t u64(const std::string& file, const std::string& name) const { return le64(sized(file, name, 8).data()); }
  BagTime time(const std::string& file, const std::string& name) const {
    const std::string& v = sized(file, name, 8);
    return {le32(v.data()), le32(v.data() + 4)};
  }
};

/// Random access to the bytes of a bag (a file, or a chunk's decompressed data), every read
/// checked against the bytes present before anything is allocated.
class Bytes {
 public:
  Bytes(std::istream& in, const std::string& file, std::string prefix) : in_(in), file_(file), prefix_(std::move(prefix)) {
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }
  std::uint64_t size() const { return size_; }

  std::string read(std::uint64_t at, std::uint64_t n) {
    std::string out(static_cast<std::size_t>(n), '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(out.data(), static_cast<std::streamsize>(n));
    if (!in_) throw FormatError(file_, fmt::format("{}byte {}", prefix_, at), "read failed");
    return out;
  }

  /// The record at `at`, which must end by `limit` (the end of the bytes, or where the index
  /// starts). `region` names what `limit` is the end of, for the message.
  Record record(std::uint64_t at, std::uint64_t limit, const char* region) {
    Record r{at, fmt::format("{}record at byte {}", prefix_, at), 0, Fields("", file_, ""), 0, 0};
    const auto check = [&](std::uint64_t from, std::uint64_t n, const char* what) {
      if (n > limit || from > limit - n)
        throw FormatError(file_, r.where,
                          fmt::format("{}{} of {} bytes at byte {} runs past the end of the {} at byte {}",
                                      limit == size_ && !prefix_.size() ? "truncated: " : "", what, n, from, region, limit));
    };
    check(at, 4, "header length");
    const std::uint32_t header_len = le32(read(at, 4).data());
    check(at + 4, header_len, "header");
    r.header = Fields(read(at + 4, header_len), file_, r.where);
    check(at + 4 + header_len, 4, "data length");
    r.data_len = le32(read(at + 4 + header_len, 4).data());
    r.data_at = at + 8 + header_len;
    check(r.data_at, r.data_len, "data");
    const std::string& op = r.field(file_, "op");
    if (op.size() != 1) throw FormatError(file_, r.where, fmt::format("header field 'op' has {} bytes, must have 1", op.size()));
    r.op = static_cast<std::uint8_t>(op[0]);
    return r;
  }
  std::string data(const Record& r) { return read(r.data_at, r.data_len); }

 private:
  std::istream& in_;
  const std::string& file_;
  std::string prefix_;
  std::uint64_t size_ = 0;
};

struct Connection {
  std::string topic, type, definition;
};

/// The earliest map message seen so far.
struct Candidate {
  BagTime time;
  Connection connection;
  std::string data;
};

class BagReader {
 public:
  BagReader(std::istream& in, const std::string& file, const std::string& topic)
      : file_(file), topic_(topic), bag_(in, file, "") {}

  MapData read() {
    check_magic();
    const Record header = bag_.record(13, bag_.size(), "file");
    if (header.op != 0x03)
      throw FormatError(file_, header.where, fmt::format("the first record must be the bag header (op 0x03), is op {:#04x}", header.op));
    const std::uint64_t index_pos = header.u64(file_, "index_pos");
    const std::uint32_t conn_count = header.u32(file_, "conn_count"), chunk_count = header.u32(file_, "chunk_count");
    const std::uint64_t body = header.end();
    std::uint64_t body_end = bag_.size();
    indexed_ = index_pos != 0;  // 0: the bag was not closed (unindexed); every chunk is read
    if (indexed_) {
      if (index_pos > bag_.size())
        throw FormatError(file_, "index_pos",
                          fmt::format("truncated: the index starts at byte {}, the file has {} bytes", index_pos, bag_.size()));
      if (index_pos < body) throw FormatError(file_, "index_pos", fmt::format("{} points into the bag header", index_pos));
      read_index(index_pos, conn_count, chunk_count);
      body_end = index_pos;
    }
    for (std::uint64_t pos = body; pos < body_end;) {
      const Record r = bag_.record(pos, body_end, indexed_ ? "records before the index" : "file");
      pos = r.end();
      if (r.op == 0x05) read_chunk(r);
      else if (r.op == 0x07) add_connection(r, bag_);
      else if (r.op == 0x02) consider_message(r, bag_);
      else if (r.op != 0x04) throw FormatError(file_, r.where, fmt::format("op {:#04x} is not a bag record here", r.op));
    }
    if (!best_) throw no_map_error();
    return decode_map(best_->connection, best_->data);
  }

 private:
  void check_magic() {
    const std::string expected = "#ROSBAG V2.0\n";
    const std::string magic = bag_.read(0, std::min<std::uint64_t>(13, bag_.size()));
    if (magic.size() < expected.size() && expected.rfind(magic, 0) == 0)
      throw FormatError(file_, "magic", fmt::format("truncated: {} bytes, the preamble '#ROSBAG V2.0' alone needs 13", magic.size()));
    if (magic.rfind("#ROSBAG V", 0) != 0) throw FormatError(file_, "magic", "not a ROS bag (it does not start with '#ROSBAG V')");
    if (magic != expected) {
      const std::string version = magic.substr(9, magic.find('\n') == std::string::npos ? std::string::npos : magic.find('\n') - 9);
      throw FormatError(file_, "version", fmt::format("ROS bag version '{}' is not supported (only 2.0)", version));
    }
  }

  void read_index(std::uint64_t index_pos, std::uint32_t conn_count, std::uint32_t chunk_count) {
    std::uint32_t conns = 0, chunks = 0;
    for (std::uint64_t pos = index_pos; pos < bag_.size();) {
      const Record r = bag_.record(pos, bag_.size(), "file");
      pos = r.end();
      if (r.op == 0x07) {
        add_connection(r, bag_);
        ++conns;
      } else if (r.op == 0x06) {
        read_chunk_info(r);
        ++chunks;
      } else {
        throw FormatError(file_, r.where, fmt::format("op {:#04x} in the index (only connections 0x07 and chunk infos 0x06)", r.op));
      }
    }
    if (conns != conn_count || chunks != chunk_count)
      throw FormatError(file_, "index",
                        fmt::format("truncated: the index holds {} connections and {} chunk infos, the bag header "
                                    "announces {} and {}",
                                    conns, chunks, conn_count, chunk_count));
  }

  void read_chunk_info(const Record& r) {
    if (const std::uint32_t ver = r.u32(file_, "ver"); ver != 1)
      throw FormatError(file_, r.where, fmt::format("chunk info version {} is not supported (only 1)", ver));
    const std::uint64_t chunk_pos = r.u64(file_, "chunk_pos");
    const std::uint32_t count = r.u32(file_, "count");
    if (r.data_len != 8ull * count)
      throw FormatError(file_, r.where, fmt::format("chunk info data has {} bytes, {} connections need {}", r.data_len, count, 8ull * count));
    const std::string d = bag_.data(r);
    auto& counts = chunk_connections_[chunk_pos];
    for (std::uint32_t i = 0; i < count; ++i) counts[le32(d.data() + 8 * i)] += le32(d.data() + 8 * i + 4);
  }

  /// Whether a connection's messages can be the map asked for.
  bool wanted(std::uint32_t conn) const {
    const auto it = connections_.find(conn);
    return it != connections_.end() && is_map_type(it->second.type) && (topic_.empty() || it->second.topic == topic_);
  }

  void read_chunk(const Record& r) {
    if (indexed_) {  // the index says which connections a chunk holds: skip those without a map
      const auto it = chunk_connections_.find(r.at);
      if (it == chunk_connections_.end() ||
          std::none_of(it->second.begin(), it->second.end(), [&](const auto& c) { return c.second > 0 && wanted(c.first); }))
        return;
    }
    const std::string& compression = r.field(file_, "compression");
    const std::uint32_t size = r.u32(file_, "size");
    std::string raw = bag_.data(r);
    std::string data;
    const std::string where = r.where + " (chunk)";
    if (compression == "none") {
      if (raw.size() != size)
        throw FormatError(file_, where, fmt::format("size {} but the uncompressed chunk holds {} bytes", size, raw.size()));
      data = std::move(raw);
    } else if (compression == "bz2") {
      data = decompress_bz2(raw, size, file_, where);
    } else if (compression == "lz4") {
      data = decompress_lz4(raw, size, file_, where);
    } else {
      throw FormatError(file_, where, fmt::format("compression '{}' is not supported (none, bz2, lz4)", compression));
    }
    std::istringstream in(std::move(data));
    Bytes chunk(in, file_, fmt::format("chunk at byte {}: ", r.at));
    std::map<std::uint32_t, std::uint32_t> counts;  // messages per connection
    for (std::uint64_t pos = 0; pos < chunk.size();) {
      const Record c = chunk.record(pos, chunk.size(), "chunk");
      pos = c.end();
      if (c.op == 0x07) {
        add_connection(c, chunk);
      } else if (c.op == 0x02) {
        consider_message(c, chunk);
        ++counts[c.u32(file_, "conn")];
      } else {
        throw FormatError(file_, c.where, fmt::format("op {:#04x} inside a chunk (only connections 0x07 and messages 0x02)", c.op));
      }
    }
    // Chunks were skipped by what the index says they hold: it must say the truth.
    if (indexed_) {
      std::map<std::uint32_t, std::uint32_t> listed;
      for (const auto& [conn, n] : chunk_connections_.at(r.at))
        if (n > 0) listed[conn] = n;
      if (listed != counts)
        throw FormatError(file_, where, fmt::format("holds messages per connection {}, its chunk info in the index says {}",
                                                    counts_text(counts), counts_text(listed)));
    }
  }

  static std::string counts_text(const std::map<std::uint32_t, std::uint32_t>& counts) {
    std::string s;
    for (const auto& [conn, n] : counts) s += fmt::format("{}{}: {}", s.empty() ? "" : ", ", conn, n);
    return "{" + s + "}";
  }

  void add_connection(const Record& r, Bytes& bytes) {
    const std::uint32_t id = r.u32(file_, "conn");
    const Fields f(bytes.data(r), file_, r.where + " (connection)");
    const auto get = [&](const char* name, bool required) {
      const std::string* v = f.find(name);
      if (!v && required) throw FormatError(file_, r.where + " (connection)", fmt::format("field '{}' missing", name));
      return v ? *v : std::string();
    };
    Connection c{r.field(file_, "topic"), get("type", true), get("message_definition", false)};
    if (const std::string* topic = f.find("topic"); topic && *topic != c.topic)
      throw FormatError(file_, r.where + " (connection)",
                        fmt::format("topic '{}' in its data, '{}' in its header", *topic, c.topic));
    // The same connection appears in its first chunk and in the index: both must agree.
    if (const auto it = connections_.find(id); it != connections_.end()) {
      const Connection& old = it->second;
      if (old.topic != c.topic || old.type != c.type || old.definition != c.definition)
        throw FormatError(file_, r.where + " (connection)",
                          fmt::format("connection {} was recorded before as {} ({}), now as {} ({})", id, old.topic,
                                      old.type, c.topic, c.type));
      return;
    }
    connections_.emplace(id, std::move(c));
  }

  void consider_message(const Record& r, Bytes& bytes) {
    const std::uint32_t conn = r.u32(file_, "conn");
    const BagTime t = r.time(file_, "time");
    if (!connections_.count(conn))
      throw FormatError(file_, r.where, fmt::format("message on connection {}, which has no connection record before it", conn));
    if (!wanted(conn) || (best_ && !(t < best_->time))) return;
    best_ = Candidate{t, connections_.at(conn), bytes.data(r)};
  }

  FormatError no_map_error() const {
    std::set<std::string> all, maps;
    for (const auto& [id, c] : connections_) {
      all.insert(fmt::format("{} ({})", c.topic, c.type));
      if (is_map_type(c.type)) maps.insert(c.topic);
    }
    const auto list = [](const std::set<std::string>& s) {
      if (s.empty()) return std::string("none");
      std::string out;
      std::size_t n = 0;
      for (const auto& x : s) {
        if (++n > 20) return out + fmt::format(", and {} more", s.size() - 20);
        out += (out.empty() ? "" : ", ") + x;
      }
      return out;
    };
    if (!topic_.empty()) {
      std::set<std::string> types;
      for (const auto& [id, c] : connections_)
        if (c.topic == topic_) types.insert(c.type);
      if (types.empty()) return FormatError(file_, "topic", fmt::format("no topic '{}' in the bag; its topics: {}", topic_, list(all)));
      bool map_type = false;
      for (const auto& t : types) map_type = map_type || is_map_type(t);
      if (!map_type)
        return FormatError(file_, "topic", fmt::format("'{}' carries {}, not a map ({}); map topics: {}", topic_,
                                                       list(types), kMapTypes, list(maps)));
      return FormatError(file_, "topic", fmt::format("'{}' holds no message", topic_));
    }
    if (maps.empty()) return FormatError(file_, "", fmt::format("no map message ({}) in the bag; its topics: {}", kMapTypes, list(all)));
    return FormatError(file_, "", fmt::format("no map message in the bag: its map topics {} hold no message", list(maps)));
  }

  MapData decode_map(const Connection& c, const std::string& bytes) const;

  const std::string& file_;
  const std::string& topic_;
  Bytes bag_;
  bool indexed_ = false;
  std::map<std::uint32_t, Connection> connections_;
  std::map<std::uint64_t, std::map<std::uint32_t, std::uint32_t>> chunk_connections_;  ///< index: messages per connection
  std::optional<Candidate> best_;
};

// ---------------------------------------------------------------------------------------------
// From a decoded message to a grid

/// Named fields of one decoded map message, each error naming the topic and the field.
class MapFields {
 public:
  MapFields(DecodedMessage m, const std::string& file, const Connection& c) : m_(std::move(m)), file_(file), c_(c) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw FormatError(file_, fmt::format("{}: {}", c_.topic, path), problem);
  }
  double number(const std::string& path) const {
    const auto it = m_.numbers.find(path);
    if (it == m_.numbers.end()) fail(path, fmt::format("missing: {}'s definition in the bag has no such number", c_.type));
    if (!std::isfinite(it->second)) fail(path, fmt::format("must be finite, got {}", it->second));
    return it->second;
  }
  double resolution(const std::string& path) const {
    const double r = number(path);
    if (!(r > 0)) fail(path, fmt::format("must be positive, got {}", r));
    return r;
  }
  /// A cell count: a whole number in [lo, 1e8].
  int count(const std::string& path, int lo) const {
    const double v = number(path);
    if (v != std::floor(v) || v < lo || v > 1e8) fail(path, fmt::format("must be a whole number in {}..1e8, got {}", lo, v));
    return static_cast<int>(v);
  }
  /// The int8 data array, checked to hold `cells` values (before the grid is allocated).
  const ArrayView& data(std::size_t cells, const std::string& size_text) const {
    const auto it = m_.arrays.find("data");
    if (it == m_.arrays.end()) fail("data", fmt::format("missing: {}'s definition in the bag has no such array", c_.type));
    if (it->second.primitive != Primitive::int8) fail("data", fmt::format("must be int8[], is {}", it->second.type_text));
    if (it->second.count != cells) fail("data", fmt::format("has {} values, {} needs {}", it->second.count, size_text, cells));
    return it->second;
  }
  const Connection& connection() const { return c_; }

 private:
  DecodedMessage m_;
  const std::string& file_;
  const Connection& c_;
};

std::string size_text(const CellIndex& size, int dim) {
  return dim == 2 ? fmt::format("{} x {}", size[0], size[1]) : fmt::format("{} x {} x {}", size[0], size[1], size[2]);
}

/// Checks the cell count against the cap of the MPL reader (2^32 cells).
void check_cells(const MapFields& f, const CellIndex& size, int dim, const char* path) {
  const std::uint64_t cells = static_cast<std::uint64_t>(size[0]) * size[1] * size[2];
  if (cells > (std::uint64_t{1} << 32)) f.fail(path, fmt::format("{} = {} cells is too many", size_text(size, dim), cells));
}

MapData voxel_map(const MapFields& f, const std::string& bytes) {
  const double res = f.resolution("resolution");
  const double ox = f.number("origin.x"), oy = f.number("origin.y"), oz = f.number("origin.z");
  const CellIndex size{f.count("dim.x", 1), f.count("dim.y", 1), std::max(1, f.count("dim.z", 0))};
  const int dim = size[2] == 1 ? 2 : 3;  // dim.z <= 1: a 2D map (its origin z is the slice's height)
  check_cells(f, size, dim, "dim");
  const std::size_t cells = static_cast<std::size_t>(size[0]) * size[1] * size[2];
  const ArrayView& data = f.data(cells, "dim " + size_text(size, dim));
  VecX origin(dim);
  origin << ox, oy;
  if (dim == 3) origin[2] = oz;
  MapData m;
  m.grid = OccupancyGrid(dim, origin, res, size, Cell::free);
  auto& out = m.grid.cells();
  for (std::size_t i = 0; i < cells; ++i) {
    const auto v = static_cast<std::int8_t>(bytes[data.offset + i]);
    if (v == 0) out[i] = static_cast<std::uint8_t>(Cell::free);
    else if (v == 100) out[i] = static_cast<std::uint8_t>(Cell::occupied);
    else if (v == -1) out[i] = static_cast<std::uint8_t>(Cell::unknown);
    else f.fail(fmt::format("data[{}]", i), fmt::format("value {} is out of range (100 occupied, 0 free, -1 unknown)", v));
  }
  return m;
}

MapData occupancy_grid(const MapFields& f, const std::string& bytes) {
  const double res = f.resolution("info.resolution");
  const CellIndex size{f.count("info.width", 1), f.count("info.height", 1), 1};
  check_cells(f, size, 2, "info.width");
  const std::string q = "info.origin.orientation.";
  const double qx = f.number(q + "x"), qy = f.number(q + "y"), qz = f.number(q + "z"), qw = f.number(q + "w");
  // The identity, or all zero (a default-constructed Pose, which ROS tools read as the identity).
  if (qx != 0 || qy != 0 || qz != 0 || (qw != 1 && qw != -1 && qw != 0))
    f.fail("info.origin.orientation",
           fmt::format("({}, {}, {}, {}) is not the identity: rotated maps are not supported", qx, qy, qz, qw));
  const std::size_t cells = static_cast<std::size_t>(size[0]) * size[1];
  const ArrayView& data = f.data(cells, "info.width x info.height " + size_text(size, 2));
  VecX origin(2);
  origin << f.number("info.origin.position.x"), f.number("info.origin.position.y");
  MapData m;
  m.grid = OccupancyGrid(2, origin, res, size, Cell::free);
  auto& out = m.grid.cells();
  for (std::size_t i = 0; i < cells; ++i) {
    const auto v = static_cast<std::int8_t>(bytes[data.offset + i]);
    if (v < -1 || v > 100) f.fail(fmt::format("data[{}]", i), fmt::format("value {} is out of range (-1 unknown, 0..100 occupancy)", v));
    // map_server's reading of an occupancy probability p = v / 100 with map_saver's thresholds.
    const Cell c = v == -1 ? Cell::unknown : v > 65 ? Cell::occupied : v < 19.6 ? Cell::free : Cell::unknown;
    out[i] = static_cast<std::uint8_t>(c);
  }
  return m;
}

MapData BagReader::decode_map(const Connection& c, const std::string& bytes) const {
  const std::string field = c.topic;
  // Bags written without definitions (rare) cannot be decoded by them.
  if (c.definition.empty()) throw FormatError(file_, field, fmt::format("the connection record of {} has no message_definition", c.type));
  const MessageSchema schema(c.type, c.definition, file_, field);
  const MapFields f(decode_message(schema, bytes, file_, field), file_, c);
  MapData m = c.type == kVoxelMap ? voxel_map(f, bytes) : occupancy_grid(f, bytes);
  m.kind = "rosbag";
  m.topic = c.topic;
  m.message_type = c.type;
  return m;
}

}  // namespace

MapData read_rosbag_map(const std::string& path, const std::string& topic) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "", "cannot open file");
  return BagReader(in, path, topic).read();
}

MapData parse_rosbag_map(const std::string& bytes, const std::string& name, const std::string& topic) {
  std::istringstream in(bytes);
  return BagReader(in, name, topic).read();
}

}  // namespace canopy
