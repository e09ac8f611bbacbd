#pragma once
// ROS 1 messages as a bag stores them: the message definition of a connection record (the
// main .msg text, then "=====" lines and "MSG: pkg/Type" sections for every nested type) and
// the serialised bytes it describes (little-endian; strings and variable arrays prefixed by a
// uint32 length). Written from the msg and serialisation specifications (wiki.ros.org/msg,
// wiki.ros.org/roscpp/Overview/MessagesSerializationAndAdaptingTypes).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace canopy::map_detail {

enum class Primitive { none, boolean, int8, uint8, int16, uint16, int32, uint32, int64, uint64, float32, float64, string, time, duration };

struct MessageType;

struct MessageField {
  std::string name;
  std::string type_text;  ///< as written, e.g. "int8[]", "geometry_msgs/Point"
  Primitive primitive = Primitive::none;  ///< none: a nested message (`nested`)
  const MessageType* nested = nullptr;
  bool array = false;
  std::optional<std::uint32_t> fixed_length;  ///< T[N]
};

struct MessageType {
  std::string name;  ///< pkg/Type
  std::vector<MessageField> fields;
  std::uint64_t min_bytes = 0;  ///< smallest serialised size (saturating)
};

/// The types of one connection's definition; `root()` is the connection's type.
class MessageSchema {
 public:
  /// Parses `definition` (the connection record's message_definition) for the type
  /// `root_type`. Throws FormatError(file, field, ...) for malformed lines, unknown or
  /// recursive types, nesting deeper than 64 levels.
  MessageSchema(const std::string& root_type, const std::string& definition, const std::string& file,
                const std::string& field);
  const MessageType& root() const { return *root_; }

 private:
  std::map<std::string, std::unique_ptr<MessageType>> types_;
  const MessageType* root_ = nullptr;
};

/// A primitive array of the message: where its elements are in the bytes.
struct ArrayView {
  Primitive primitive = Primitive::none;
  std::string type_text;
  std::size_t offset = 0;  ///< of the first element
  std::size_t count = 0;
};

/// The fields of one message outside arrays of messages, by dotted path ("info.origin.position.x"):
/// numbers (float32 read as the shortest decimal that rounds to it, e.g. 0.05f -> 0.05; time and
/// duration as seconds) and primitive arrays.
struct DecodedMessage {
  std::map<std::string, double> numbers;
  std::map<std::string, ArrayView> arrays;
};

/// Walks `bytes` by the schema; every byte must be consumed. Throws FormatError(file, field, ...)
/// when the bytes end early or are left over.
DecodedMessage decode_message(const MessageSchema& schema, const std::string& bytes, const std::string& file,
                              const std::string& field);

}  // namespace canopy::map_detail
