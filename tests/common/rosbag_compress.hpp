#pragma once
// Chunk compressors for tests/common/rosbag_writer.hpp (BagLayout::compress): bz2 (libbz2)
// and lz4 (liblz4's frame format, as rosbag's roslz4 writes). Link BZip2::BZip2 and
// PkgConfig::LZ4.
#include <bzlib.h>
#include <lz4frame.h>

#include <stdexcept>
#include <string>

#include "common/rosbag_writer.hpp"

namespace canopy::test {

inline std::string bz2_compress(const std::string& in) {
  std::string out(in.size() + in.size() / 100 + 600, '\0');  // libbz2's documented bound
  unsigned len = static_cast<unsigned>(out.size());
  if (BZ2_bzBuffToBuffCompress(out.data(), &len, const_cast<char*>(in.data()), static_cast<unsigned>(in.size()), 9, 0, 0) != BZ_OK)
    throw std::runtime_error("bz2 compression failed");
  out.resize(len);
  return out;
}

inline std::string lz4_compress(const std::string& in) {
  std::string out(LZ4F_compressFrameBound(in.size(), nullptr), '\0');
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
  if (LZ4F_isError(n)) throw std::runtime_error("lz4 compression failed");
  out.resize(n);
  return out;
}

/// A layout with chunks compressed by `compression` ("none", "bz2" or "lz4").
inline BagLayout compressed_layout(const std::string& compression) {
  BagLayout l;
  l.compression = compression;
  if (compression == "bz2") l.compress = bz2_compress;
  if (compression == "lz4") l.compress = lz4_compress;
  return l;
}

}  // namespace canopy::test
