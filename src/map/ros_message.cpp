// ROS 1 message definitions and deserialisation (ros_message.hpp).
#include "ros_message.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <set>

#include "canopy/core/error.hpp"

namespace canopy::map_detail {

static_assert(std::endian::native == std::endian::little, "the bag reader assumes a little-endian host");

namespace {

constexpr int kMaxNesting = 64;
constexpr std::uint64_t kSaturated = std::uint64_t{1} << 62;

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) { return b != 0 && a > kSaturated / b ? kSaturated : a * b; }
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return std::min(kSaturated, a + b); }

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

Primitive primitive_of(const std::string& t) {
  static const std::map<std::string, Primitive> table = {
      {"bool", Primitive::boolean}, {"int8", Primitive::int8},       {"byte", Primitive::int8},
      {"uint8", Primitive::uint8},  {"char", Primitive::uint8},      {"int16", Primitive::int16},
      {"uint16", Primitive::uint16}, {"int32", Primitive::int32},    {"uint32", Primitive::uint32},
      {"int64", Primitive::int64},  {"uint64", Primitive::uint64},   {"float32", Primitive::float32},
      {"float64", Primitive::float64}, {"string", Primitive::string}, {"time", Primitive::time},
      {"duration", Primitive::duration}};
  const auto it = table.find(t);
  return it == table.end() ? Primitive::none : it->second;
}

/// Serialised size of a fixed-size primitive (0 for string).
std::uint64_t primitive_bytes(Primitive p) {
  switch (p) {
    case Primitive::boolean: case Primitive::int8: case Primitive::uint8: return 1;
    case Primitive::int16: case Primitive::uint16: return 2;
    case Primitive::int32: case Primitive::uint32: case Primitive::float32: return 4;
    case Primitive::int64: case Primitive::uint64: case Primitive::float64: case Primitive::time: case Primitive::duration: return 8;
    default: return 0;
  }
}

bool is_name(const std::string& s, bool slash) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(),
                     [&](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (slash && c == '/'); });
}

struct Section {
  std::string name;
  std::vector<std::string> lines;
};

class Builder {
 public:
  Builder(const std::string& file, const std::string& field, std::map<std::string, std::unique_ptr<MessageType>>& types)
      : file_(file), field_(field), types_(types) {}

  void split(const std::string& root_type, const std::string& text) {
    Section current{root_type, {}};
    bool want_msg_line = false;
    std::size_t begin = 0;
    while (begin <= text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string::npos) end = text.size();
      const std::string line = trim(text.substr(begin, end - begin));
      begin = end + 1;
      if (want_msg_line) {
        if (line.empty()) continue;
        if (line.rfind("MSG:", 0) != 0) fail(fmt::format("'{}' follows a '===' line; expected 'MSG: package/Type'", line));
        add(std::move(current));
        current = Section{trim(line.substr(4)), {}};
        want_msg_line = false;
      } else if (line.size() >= 3 && line.find_first_not_of('=') == std::string::npos) {
        want_msg_line = true;
      } else {
        current.lines.push_back(line);
      }
    }
    if (want_msg_line) fail("the definition ends after a '===' line");
    add(std::move(current));
  }

  const MessageType* resolve(const std::string& name, int depth) {
    if (const auto it = types_.find(name); it != types_.end()) return it->second.get();
    if (depth > kMaxNesting) fail(fmt::format("messages nest deeper than {} levels", kMaxNesting));
    if (!in_progress_.insert(name).second) fail(fmt::format("type {} contains itself", name));
    const auto sec = sections_.find(name);
    if (sec == sections_.end()) fail(fmt::format("type {} is not defined in the connection's message definition", name));
    auto type = std::make_unique<MessageType>();
    type->name = name;
    const std::string package = name.find('/') == std::string::npos ? "" : name.substr(0, name.find('/'));
    for (const std::string& raw : sec->second.lines) {
      if (raw.empty() || raw[0] == '#') continue;
      const std::size_t hash = raw.find('#'), eq = raw.find('=');
      if (eq != std::string::npos && (hash == std::string::npos || eq < hash)) continue;  // a constant
      const std::string line = trim(raw.substr(0, hash));
      if (line.empty()) continue;
      type->fields.push_back(parse_field(line, name, package, depth));
      const MessageField& f = type->fields.back();
      const std::uint64_t element = f.primitive == Primitive::none     ? f.nested->min_bytes
                                    : f.primitive == Primitive::string ? 4
                                                                       : primitive_bytes(f.primitive);
      type->min_bytes = saturating_add(type->min_bytes, !f.array ? element : f.fixed_length ? saturating_mul(*f.fixed_length, element) : 4);
    }
    in_progress_.erase(name);
    return types_.emplace(name, std::move(type)).first->second.get();
  }

 private:
  /// "type name" (the type possibly with [] or [N]); nested types resolved in `package`.
  MessageField parse_field(const std::string& line, const std::string& owner, const std::string& package, int depth) {
    const std::size_t gap = line.find_first_of(" \t");
    const std::string type = line.substr(0, gap);
    const std::string name = gap == std::string::npos ? "" : trim(line.substr(gap));
    if (!is_name(name, false)) fail(fmt::format("{}: '{}' is not 'type name'", owner, line));
    MessageField f;
    f.name = name;
    f.type_text = type;
    std::string base = type;
    if (const std::size_t open = type.find('['); open != std::string::npos) {
      if (type.back() != ']') fail(fmt::format("{}.{}: bad array type '{}'", owner, name, type));
      const std::string len = type.substr(open + 1, type.size() - open - 2);
      base = type.substr(0, open);
      f.array = true;
      if (!len.empty()) {
        if (len.size() > 9 || !std::all_of(len.begin(), len.end(), [](char c) { return c >= '0' && c <= '9'; }))
          fail(fmt::format("{}.{}: bad array length in '{}'", owner, name, type));
        f.fixed_length = static_cast<std::uint32_t>(std::stoul(len));
      }
    }
    if (!is_name(base, true)) fail(fmt::format("{}.{}: bad type '{}'", owner, name, type));
    f.primitive = primitive_of(base);
    if (f.primitive == Primitive::none) f.nested = resolve(qualified(base, package), depth + 1);
    return f;
  }

  /// The full name of a nested type as written in a message of `package`: Header is
  /// std_msgs/Header, a bare name is looked up in the same package, then by its name alone.
  std::string qualified(const std::string& base, const std::string& package) const {
    if (base == "Header") return "std_msgs/Header";
    if (base.find('/') != std::string::npos) return base;
    const std::string same = package + "/" + base;
    if (sections_.count(same)) return same;
    std::string found;
    for (const auto& [n, sec] : sections_)
      if (n.size() > base.size() && n.compare(n.size() - base.size() - 1, std::string::npos, "/" + base) == 0) {
        if (!found.empty()) fail(fmt::format("type {} is ambiguous ({} or {})", base, found, n));
        found = n;
      }
    return found.empty() ? same : found;
  }

  [[noreturn]] void fail(const std::string& problem) const { throw FormatError(file_, field_, "message definition: " + problem); }
  void add(Section s) {
    const std::string name = s.name;
    if (!sections_.emplace(name, std::move(s)).second) fail(fmt::format("type {} is defined twice", name));
  }

  const std::string& file_;
  const std::string& field_;
  std::map<std::string, std::unique_ptr<MessageType>>& types_;
  std::map<std::string, Section> sections_;
  std::set<std::string> in_progress_;
};

/// Reads the serialised bytes of a message by its type.
class Decoder {
 public:
  Decoder(const std::string& bytes, const std::string& file, const std::string& field)
      : bytes_(bytes), file_(file), field_(field) {}

  void message(const MessageType& type, const std::string& prefix, DecodedMessage* out) {
    for (const MessageField& f : type.fields) {
      const std::string path = prefix + f.name;
      if (!f.array) {
        if (f.primitive == Primitive::none) message(*f.nested, path + ".", out);
        else if (f.primitive == Primitive::string) skip_string(path);
        else if (const double v = number(f.primitive, path); out) out->numbers[path] = v;
        continue;
      }
      std::uint64_t count = f.fixed_length ? *f.fixed_length : u32(path);
      if (f.primitive == Primitive::none || f.primitive == Primitive::string) {
        const std::uint64_t element = f.primitive == Primitive::string ? 4 : f.nested->min_bytes;
        need(saturating_mul(count, element), path);  // before looping over an untrusted count
        if (element == 0) continue;                    // elements without fields take no bytes
        for (std::uint64_t i = 0; i < count; ++i) {
          if (f.primitive == Primitive::string) skip_string(path);
          else message(*f.nested, "", nullptr);  // fields inside arrays of messages are not kept
        }
        continue;
      }
      const std::uint64_t size = saturating_mul(count, primitive_bytes(f.primitive));
      need(size, path);
      if (out) out->arrays[path] = ArrayView{f.primitive, f.type_text, pos_, static_cast<std::size_t>(count)};
      pos_ += size;
    }
  }

  void finish() const {
    if (pos_ != bytes_.size())
      throw FormatError(file_, field_,
                        fmt::format("the message has {} bytes, its definition describes {}: the definition does not "
                                    "match the data",
                                    bytes_.size(), pos_));
  }

 private:
  void need(std::uint64_t n, const std::string& path) const {
    if (n > bytes_.size() - pos_)
      throw FormatError(file_, field_ + ": " + path,
                        fmt::format("the message ends early: {} bytes needed at byte {}, {} left", n, pos_, bytes_.size() - pos_));
  }
  template <class T>
  T raw(const std::string& path) {
    need(sizeof(T), path);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::uint32_t u32(const std::string& path) { return raw<std::uint32_t>(path); }
  void skip_string(const std::string& path) {
    const std::uint32_t n = u32(path);
    need(n, path);
    pos_ += n;
  }
  double number(Primitive p, const std::string& path) {
    switch (p) {
      case Primitive::boolean: case Primitive::uint8: return raw<std::uint8_t>(path);
      case Primitive::int8: return raw<std::int8_t>(path);
      case Primitive::int16: return raw<std::int16_t>(path);
      case Primitive::uint16: return raw<std::uint16_t>(path);
      case Primitive::int32: return raw<std::int32_t>(path);
      case Primitive::uint32: return raw<std::uint32_t>(path);
      case Primitive::int64: return static_cast<double>(raw<std::int64_t>(path));
      case Primitive::uint64: return static_cast<double>(raw<std::uint64_t>(path));
      case Primitive::float32: {
        // The shortest decimal that rounds to the float: what the writer meant (0.05f -> 0.05).
        const float f = raw<float>(path);
        return std::strtod(fmt::format("{}", f).c_str(), nullptr);
      }
      case Primitive::float64: return raw<double>(path);
      case Primitive::time: {
        const double sec = raw<std::uint32_t>(path);
        return sec + raw<std::uint32_t>(path) * 1e-9;
      }
      case Primitive::duration: {
        const double sec = raw<std::int32_t>(path);
        return sec + raw<std::int32_t>(path) * 1e-9;
      }
      default: return 0;
    }
  }

  const std::string& bytes_;
  const std::string& file_;
  const std::string& field_;
  std::size_t pos_ = 0;
};

}  // namespace

MessageSchema::MessageSchema(const std::string& root_type, const std::string& definition, const std::string& file,
                             const std::string& field) {
  Builder b(file, field, types_);
  b.split(root_type, definition);
  root_ = b.resolve(root_type, 0);
}

DecodedMessage decode_message(const MessageSchema& schema, const std::string& bytes, const std::string& file,
                              const std::string& field) {
  DecodedMessage out;
  Decoder d(bytes, file, field);
  d.message(schema.root(), "", &out);
  d.finish();
  return out;
}

}  // namespace canopy::map_detail
