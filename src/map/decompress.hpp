#pragma once
// Decompression of ROS bag chunks: bz2 (libbz2) and lz4 (liblz4's frame format, which rosbag's
// roslz4 writes).
#include <cstdint>
#include <string>

namespace canopy::map_detail {

/// Decompresses `data` to exactly `size` bytes. The output grows as bytes come out (never
/// allocated from `size` alone, which is untrusted). Throws FormatError(file, field, ...) when
/// the data is corrupt, ends early, or decompresses to another size.
std::string decompress_bz2(const std::string& data, std::uint32_t size, const std::string& file,
                           const std::string& field);
std::string decompress_lz4(const std::string& data, std::uint32_t size, const std::string& file,
                           const std::string& field);

}  // namespace canopy::map_detail
