// PNG decoding for map_server images, written from the PNG (ISO 15948) and DEFLATE / zlib
// (RFC 1950 / 1951) specifications, so the map module needs no zlib or libpng.
#include "png_decode.hpp"

#include <array>
#include <cstdint>
#include <fmt/format.h>
#include <vector>

#include "canopy/core/error.hpp"

namespace canopy::map_detail {

namespace {

struct Fail {
  std::string what;
};

// ------------------------------------------------------------------------------------------
// DEFLATE

class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size) : d_(data), n_(size) {}
  int bit() {
    if (pos_ >= n_) throw Fail{"compressed data ends early"};
    const int b = (d_[pos_] >> bit_) & 1;
    if (++bit_ == 8) bit_ = 0, ++pos_;
    return b;
  }
  unsigned bits(int count) {  // LSB first
    unsigned v = 0;
    for (int i = 0; i < count; ++i) v |= static_cast<unsigned>(bit()) << i;
    return v;
  }
  void align() {
    if (bit_) bit_ = 0, ++pos_;
  }
  std::uint8_t byte() {
    if (pos_ >= n_) throw Fail{"compressed data ends early"};
    return d_[pos_++];
  }
  std::size_t position() const { return pos_; }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  int bit_ = 0;
};

/// Canonical Huffman code: count of codes per length and symbols in code order.
struct Huffman {
  std::array<int, 16> count{};
  std::vector<int> symbol;

  explicit Huffman(const std::vector<int>& lengths) {
    for (int l : lengths) ++count[l];
    count[0] = 0;
    int left = 1;  // over-subscription check
    for (int len = 1; len < 16; ++len) {
      left = left * 2 - count[len];
      if (left < 0) throw Fail{"over-subscribed Huffman code"};
    }
    std::array<int, 16> offset{};
    for (int len = 1; len < 15; ++len) offset[len + 1] = offset[len] + count[len];
    symbol.assign(lengths.size(), 0);
    for (std::size_t s = 0; s < lengths.size(); ++s)
      if (lengths[s]) symbol[offset[lengths[s]]++] = static_cast<int>(s);
  }

  int decode(BitReader& in) const {
    int code = 0, first = 0, index = 0;
    for (int len = 1; len < 16; ++len) {
      code |= in.bit();
      const int c = count[len];
      if (code - first < c) return symbol[index + code - first];
      index += c;
      first = (first + c) << 1;
      code <<= 1;
    }
    throw Fail{"invalid Huffman code"};
  }
};

constexpr int kLenBase[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLenExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kDistBase[30] = {1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr int kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void inflate_block(BitReader& in, std::vector<std::uint8_t>& out, const Huffman& lit, const Huffman& dist, std::size_t limit) {
  while (true) {
    const int sym = lit.decode(in);
    if (sym < 256) {
      out.push_back(static_cast<std::uint8_t>(sym));
    } else if (sym == 256) {
      return;
    } else {
      const int li = sym - 257;
      if (li >= 29) throw Fail{"invalid length symbol"};
      const std::size_t len = kLenBase[li] + in.bits(kLenExtra[li]);
      const int di = dist.decode(in);
      if (di >= 30) throw Fail{"invalid distance symbol"};
      const std::size_t d = kDistBase[di] + in.bits(kDistExtra[di]);
      if (d > out.size()) throw Fail{"distance reaches before the start of the data"};
      const std::size_t from = out.size() - d;
      for (std::size_t i = 0; i < len; ++i) out.push_back(out[from + i]);
    }
    if (out.size() > limit) throw Fail{"decompressed data larger than the image"};
  }
}

std::vector<std::uint8_t> inflate(const std::uint8_t* data, std::size_t size, std::size_t limit) {
  BitReader in(data, size);
  std::vector<std::uint8_t> out;
  bool last = false;
  while (!last) {
    last = in.bit();
    const unsigned type = in.bits(2);
    if (type == 0) {
      in.align();
      const unsigned len = in.byte() | (in.byte() << 8);
      const unsigned nlen = in.byte() | (in.byte() << 8);
      if ((len ^ 0xffffu) != nlen) throw Fail{"stored block length check failed"};
      for (unsigned i = 0; i < len; ++i) out.push_back(in.byte());
      if (out.size() > limit) throw Fail{"decompressed data larger than the image"};
    } else if (type == 1) {
      std::vector<int> l(288);
      for (int i = 0; i < 288; ++i) l[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
      static const Huffman fixed_lit(l), fixed_dist(std::vector<int>(30, 5));
      inflate_block(in, out, fixed_lit, fixed_dist, limit);
    } else if (type == 2) {
      const int hlit = static_cast<int>(in.bits(5)) + 257, hdist = static_cast<int>(in.bits(5)) + 1,
                hclen = static_cast<int>(in.bits(4)) + 4;
      static constexpr int order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
      std::vector<int> cl(19, 0);
      for (int i = 0; i < hclen; ++i) cl[order[i]] = static_cast<int>(in.bits(3));
      const Huffman clh(cl);
      std::vector<int> lengths;
      while (static_cast<int>(lengths.size()) < hlit + hdist) {
        const int sym = clh.decode(in);
        if (sym < 16) {
          lengths.push_back(sym);
        } else {
          int rep, val = 0;
          if (sym == 16) {
            if (lengths.empty()) throw Fail{"repeat with no previous length"};
            val = lengths.back();
            rep = 3 + static_cast<int>(in.bits(2));
          } else if (sym == 17) {
            rep = 3 + static_cast<int>(in.bits(3));
          } else {
            rep = 11 + static_cast<int>(in.bits(7));
          }
          if (static_cast<int>(lengths.size()) + rep > hlit + hdist) throw Fail{"too many code lengths"};
          lengths.insert(lengths.end(), rep, val);
        }
      }
      if (lengths[256] == 0) throw Fail{"no end-of-block code"};
      const Huffman lit(std::vector<int>(lengths.begin(), lengths.begin() + hlit));
      const Huffman dist(std::vector<int>(lengths.begin() + hlit, lengths.end()));
      inflate_block(in, out, lit, dist, limit);
    } else {
      throw Fail{"invalid block type"};
    }
  }
  return out;
}

std::vector<std::uint8_t> zlib_decompress(const std::vector<std::uint8_t>& z, std::size_t limit) {
  if (z.size() < 6) throw Fail{"zlib stream too short"};
  const unsigned cmf = z[0], flg = z[1];
  if ((cmf & 0x0f) != 8 || (cmf >> 4) > 7 || ((cmf << 8) | flg) % 31 != 0) throw Fail{"bad zlib header"};
  if (flg & 0x20) throw Fail{"zlib preset dictionary not allowed"};
  std::vector<std::uint8_t> out = inflate(z.data() + 2, z.size() - 2, limit);
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t byte : out) a = (a + byte) % 65521, b = (b + a) % 65521;
  // The Adler-32 is the last four bytes of the stream.
  const std::size_t e = z.size() - 4;
  const std::uint32_t stored = (static_cast<std::uint32_t>(z[e]) << 24) | (z[e + 1] << 16) | (z[e + 2] << 8) | z[e + 3];
  if (stored != ((b << 16) | a)) throw Fail{"zlib checksum mismatch (corrupt image data)"};
  return out;
}

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3];
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/// Undoes the scanline filters of one (sub-)image in place; returns the raw rows.
std::vector<std::uint8_t> unfilter(const std::uint8_t* data, std::size_t w, std::size_t h, std::size_t row_bytes, std::size_t bpp) {
  std::vector<std::uint8_t> out(row_bytes * h);
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t filter = data[y * (row_bytes + 1)];
    const std::uint8_t* src = data + y * (row_bytes + 1) + 1;
    std::uint8_t* dst = out.data() + y * row_bytes;
    const std::uint8_t* up = y ? dst - row_bytes : nullptr;
    for (std::size_t i = 0; i < row_bytes; ++i) {
      const int a = i >= bpp ? dst[i - bpp] : 0, b = up ? up[i] : 0, c = up && i >= bpp ? up[i - bpp] : 0;
      int v = src[i];
      switch (filter) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += b; break;
        case 3: v += (a + b) / 2; break;
        case 4: v += paeth(a, b, c); break;
        default: throw Fail{fmt::format("unknown scanline filter {}", filter)};
      }
      dst[i] = static_cast<std::uint8_t>(v);
    }
  }
  (void)w;
  return out;
}

}  // namespace

GrayImage decode_png(const std::string& bytes, const std::string& file) {
  try {
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
    const std::size_t n = bytes.size();
    std::size_t pos = 8;
    std::uint32_t width = 0, height = 0;
    int depth = 0, colour = -1, interlace = 0;
    std::vector<std::array<std::uint8_t, 3>> palette;
    std::vector<std::uint8_t> idat;
    bool seen_end = false;
    while (!seen_end) {
      if (pos + 12 > n) throw Fail{"truncated (no IEND chunk)"};
      const std::uint32_t len = be32(p + pos);
      if (len > n - pos - 12) throw Fail{"truncated chunk"};
      const std::string type(bytes.data() + pos + 4, 4);
      const std::uint8_t* d = p + pos + 8;
      if (crc32(p + pos + 4, len + 4) != be32(d + len)) throw Fail{fmt::format("CRC mismatch in chunk {}", type)};
      if (type == "IHDR") {
        if (len != 13) throw Fail{"bad IHDR"};
        width = be32(d);
        height = be32(d + 4);
        depth = d[8];
        colour = d[9];
        interlace = d[12];
        if (d[10] != 0 || d[11] != 0) throw Fail{"unknown compression or filter method"};
        if (interlace > 1) throw Fail{"unknown interlace method"};
      } else if (type == "PLTE") {
        if (len % 3 || len == 0 || len > 768) throw Fail{"bad palette"};
        for (std::uint32_t i = 0; i < len; i += 3) palette.push_back({d[i], d[i + 1], d[i + 2]});
      } else if (type == "IDAT") {
        idat.insert(idat.end(), d, d + len);
      } else if (type == "IEND") {
        seen_end = true;
      } else if (!(type[0] & 0x20)) {
        throw Fail{fmt::format("unknown critical chunk {}", type)};
      }
      pos += 12 + len;
    }
    if (colour < 0) throw Fail{"no IHDR chunk"};
    if (width == 0 || height == 0 || static_cast<std::uint64_t>(width) * height > (1ULL << 31))
      throw Fail{fmt::format("bad image size {} x {}", width, height)};
    int channels;
    switch (colour) {
      case 0: channels = 1; break;
      case 2: channels = 3; break;
      case 3: channels = 1; break;
      case 4: channels = 2; break;
      case 6: channels = 4; break;
      default: throw Fail{fmt::format("unknown colour type {}", colour)};
    }
    const bool depth_ok = colour == 0 ? (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)
                          : colour == 3 ? (depth == 1 || depth == 2 || depth == 4 || depth == 8)
                                        : (depth == 8 || depth == 16);
    if (!depth_ok) throw Fail{fmt::format("bit depth {} not allowed for colour type {}", depth, colour)};
    if (colour == 3 && palette.empty()) throw Fail{"palette image without PLTE"};
    const std::size_t bits_pp = static_cast<std::size_t>(channels) * depth;
    const std::size_t bpp = std::max<std::size_t>(1, bits_pp / 8);

    // Pass geometry (Adam7 or a single pass).
    struct Pass {
      int x0, y0, dx, dy;
    };
    const std::vector<Pass> passes = interlace ? std::vector<Pass>{{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                                                   {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}}
                                               : std::vector<Pass>{{0, 0, 1, 1}};
    std::size_t expected = 0;
    for (const auto& ps : passes) {
      const std::size_t pw = (width - ps.x0 + ps.dx - 1) / ps.dx, ph = (height - ps.y0 + ps.dy - 1) / ps.dy;
      if (width > static_cast<std::uint32_t>(ps.x0) && height > static_cast<std::uint32_t>(ps.y0) && pw && ph)
        expected += ph * (1 + (pw * bits_pp + 7) / 8);
    }
    const std::vector<std::uint8_t> raw = zlib_decompress(idat, expected);
    if (raw.size() != expected)
      throw Fail{fmt::format("image data has {} bytes, {} x {} needs {}", raw.size(), width, height, expected)};

    GrayImage img;
    img.width = static_cast<int>(width);
    img.height = static_cast<int>(height);
    img.maxval = colour == 3 ? 255 : (1 << depth) - 1;
    img.pixels.assign(static_cast<std::size_t>(width) * height, 0);
    std::size_t offset = 0;
    for (const auto& ps : passes) {
      if (width <= static_cast<std::uint32_t>(ps.x0) || height <= static_cast<std::uint32_t>(ps.y0)) continue;
      const std::size_t pw = (width - ps.x0 + ps.dx - 1) / ps.dx, ph = (height - ps.y0 + ps.dy - 1) / ps.dy;
      const std::size_t row_bytes = (pw * bits_pp + 7) / 8;
      const std::vector<std::uint8_t> rows = unfilter(raw.data() + offset, pw, ph, row_bytes, bpp);
      offset += ph * (row_bytes + 1);
      auto sample = [&](const std::uint8_t* row, std::size_t index) -> unsigned {  // index-th sample of the row
        if (depth == 16) return (row[2 * index] << 8) | row[2 * index + 1];
        if (depth == 8) return row[index];
        const std::size_t bit = index * depth;
        return (row[bit / 8] >> (8 - depth - bit % 8)) & ((1u << depth) - 1);
      };
      for (std::size_t y = 0; y < ph; ++y) {
        const std::uint8_t* row = rows.data() + y * row_bytes;
        for (std::size_t x = 0; x < pw; ++x) {
          unsigned v;
          if (colour == 3) {
            const unsigned idx = sample(row, x);
            if (idx >= palette.size()) throw Fail{fmt::format("palette index {} out of range", idx)};
            v = (palette[idx][0] + palette[idx][1] + palette[idx][2] + 1) / 3;
          } else if (colour == 2 || colour == 6) {
            const std::size_t c0 = x * channels;
            v = (sample(row, c0) + sample(row, c0 + 1) + sample(row, c0 + 2) + 1) / 3;
          } else {
            v = sample(row, x * channels);  // grey (alpha ignored)
          }
          const std::size_t X = ps.x0 + x * ps.dx, Y = ps.y0 + y * ps.dy;
          img.pixels[Y * width + X] = static_cast<std::uint16_t>(v);
        }
      }
    }
    return img;
  } catch (const Fail& f) {
    throw FormatError(file, "", "unreadable PNG: " + f.what);
  }
}

}  // namespace canopy::map_detail
