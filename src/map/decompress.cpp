// bz2 and lz4 decompression of ROS bag chunks (decompress.hpp).
#include "decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>

#include <algorithm>
#include <fmt/format.h>

#include "canopy/core/error.hpp"

namespace canopy::map_detail {

namespace {

/// The output buffer of a decompressor: starts small and doubles up to the declared size, so
/// memory follows the bytes actually produced.
class Output {
 public:
  explicit Output(std::uint32_t size) : size_(size) { out_.resize(std::min<std::size_t>(size_, 1 << 16)); }
  /// Room after `used` bytes, growing the buffer when it is full; 0 once `size` bytes are used.
  std::size_t room(std::size_t used) {
    if (used == out_.size() && out_.size() < size_) out_.resize(std::min<std::size_t>(size_, 2 * out_.size()));
    return out_.size() - used;
  }
  char* at(std::size_t used) { return out_.data() + used; }
  std::string take(std::size_t used) {
    out_.resize(used);
    return std::move(out_);
  }

 private:
  std::uint32_t size_;
  std::string out_;
};

std::string size_mismatch(const char* what, std::size_t got, std::uint32_t size, bool more) {
  return more ? fmt::format("{} data decompresses to more than the chunk's size {}", what, size)
              : fmt::format("{} data ends early: {} bytes of the chunk's size {}", what, got, size);
}

}  // namespace

std::string decompress_bz2(const std::string& data, std::uint32_t size, const std::string& file,
                           const std::string& field) {
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) throw FormatError(file, field, "bz2: cannot initialise libbz2");
  struct End {
    bz_stream* s;
    ~End() { BZ2_bzDecompressEnd(s); }
  } end{&s};
  Output out(size);
  std::size_t used = 0;
  s.next_in = const_cast<char*>(data.data());
  std::size_t in_left = data.size();
  while (true) {
    // avail_in / avail_out are unsigned int: feed at most 1 GB at a time.
    const unsigned feed = static_cast<unsigned>(std::min<std::size_t>(in_left, 1u << 30));
    s.avail_in = feed;
    const std::size_t room = out.room(used);
    s.next_out = out.at(used);
    s.avail_out = static_cast<unsigned>(std::min<std::size_t>(room, 1u << 30));
    const unsigned out_before = s.avail_out;
    const int rc = BZ2_bzDecompress(&s);
    used += out_before - s.avail_out;
    in_left -= feed - s.avail_in;
    if (rc == BZ_STREAM_END) break;
    if (rc != BZ_OK) throw FormatError(file, field, fmt::format("bz2 data is corrupt (libbz2 error {})", rc));
    if (s.avail_out == out_before && s.avail_in == feed)  // no progress: output full, or input used up
      throw FormatError(file, field, size_mismatch("bz2", used, size, room == 0));
  }
  if (in_left != 0) throw FormatError(file, field, fmt::format("{} bytes after the end of the bz2 stream", in_left));
  if (used != size) throw FormatError(file, field, size_mismatch("bz2", used, size, false));
  return out.take(used);
}

std::string decompress_lz4(const std::string& data, std::uint32_t size, const std::string& file,
                           const std::string& field) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    throw FormatError(file, field, "lz4: cannot initialise liblz4");
  struct Free {
    LZ4F_dctx* ctx;
    ~Free() { LZ4F_freeDecompressionContext(ctx); }
  } free_ctx{ctx};
  Output out(size);
  std::size_t used = 0, consumed = 0;
  while (true) {
    const std::size_t room = out.room(used);
    std::size_t dst = room, src = data.size() - consumed;
    const std::size_t hint = LZ4F_decompress(ctx, out.at(used), &dst, data.data() + consumed, &src, nullptr);
    if (LZ4F_isError(hint))
      throw FormatError(file, field, fmt::format("lz4 data is corrupt ({})", LZ4F_getErrorName(hint)));
    used += dst;
    consumed += src;
    if (hint == 0) break;  // end of the frame
    if (dst == 0 && src == 0)  // no progress: output full, or input used up
      throw FormatError(file, field, size_mismatch("lz4", used, size, room == 0));
  }
  if (consumed != data.size())
    throw FormatError(file, field, fmt::format("{} bytes after the end of the lz4 frame", data.size() - consumed));
  if (used != size) throw FormatError(file, field, size_mismatch("lz4", used, size, false));
  return out.take(used);
}

}  // namespace canopy::map_detail
