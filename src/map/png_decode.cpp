// PNG decoding for map_server images with libpng (decoding from memory).
//
// libpng reports errors by longjmp to the setjmp of the caller. A longjmp is only defined in
// C++ when no frame it skips would run a non-trivial destructor, so everything libpng can
// longjmp out of is C-style: the two stage functions below (each with its own setjmp, holding
// plain pointers only) and the read and error callbacks. The C++ function decode_png owns the
// buffers and the libpng structs and calls the stages; a longjmp never leaves a stage function.
#include "png_decode.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <vector>

#include "canopy/core/error.hpp"

namespace canopy::map_detail {

namespace {

/// The bytes being decoded and libpng's last error message (trivially destructible: it lives
/// in decode_png's frame, which no longjmp crosses).
struct PngSource {
  const unsigned char* data;
  std::size_t size;
  std::size_t pos;
  char message[256];
};

void read_bytes(png_structp png, png_bytep out, std::size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->pos) png_error(png, "truncated (the file ends inside a chunk)");
  std::memcpy(out, src->data + src->pos, n);
  src->pos += n;
}

void on_error(png_structp png, png_const_charp message) {
  auto* src = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(src->message, sizeof src->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

struct PngHeader {
  png_uint_32 width, height;
  int depth, colour, interlace;
};

/// Reads the chunks up to the image data. Returns false after a libpng error.
bool read_header(png_structp png, png_infop info, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  // Every CRC error and every "benign" error is an error: a map must not be half-read.
  png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
  png_set_benign_errors(png, 0);
  png_read_info(png, info);
  png_get_IHDR(png, info, &header->width, &header->height, &header->depth, &header->colour, &header->interlace,
               nullptr, nullptr);
  if (header->depth < 8) png_set_packing(png);  // one byte per sample, values unscaled
  png_set_interlace_handling(png);               // Adam7 passes merged into full rows
  png_read_update_info(png, info);
  return true;
}

/// Reads every row, then the chunks up to IEND (their CRCs included). False after an error.
bool read_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

/// Frees libpng's structs on every path out of decode_png.
struct PngStructs {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngStructs() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

}  // namespace

GrayImage decode_png(const std::string& bytes, const std::string& file) {
  const auto fail = [&](const std::string& what) { return FormatError(file, "", "unreadable PNG: " + what); };
  PngSource src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0, {0}};
  PngStructs s;
  s.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &src, on_error, on_warning);
  if (!s.png) throw fail("libpng could not be initialised");
  s.info = png_create_info_struct(s.png);
  if (!s.info) throw fail("libpng could not be initialised");
  png_set_read_fn(s.png, &src, read_bytes);

  PngHeader h{};
  if (!read_header(s.png, s.info, &h)) throw fail(src.message);
  if (static_cast<std::uint64_t>(h.width) * h.height > (1ULL << 31))
    throw fail(fmt::format("bad image size {} x {}", h.width, h.height));
  int channels;
  switch (h.colour) {
    case PNG_COLOR_TYPE_GRAY: channels = 1; break;
    case PNG_COLOR_TYPE_RGB: channels = 3; break;
    case PNG_COLOR_TYPE_PALETTE: channels = 1; break;
    case PNG_COLOR_TYPE_GRAY_ALPHA: channels = 2; break;
    case PNG_COLOR_TYPE_RGB_ALPHA: channels = 4; break;
    default: throw fail(fmt::format("unknown colour type {}", h.colour));
  }
  // The header's size is untrusted: DEFLATE expands at most 1032-fold, so image data that the
  // file cannot hold is refused before the rows are allocated.
  const std::uint64_t packed_row = (static_cast<std::uint64_t>(h.width) * channels * h.depth + 7) / 8;
  const std::uint64_t raw = (packed_row + 1) * h.height;
  if (raw > 1032 * static_cast<std::uint64_t>(bytes.size()) + 1024)
    throw fail(fmt::format("truncated: {} x {} pixels need {} bytes of image data, more than {} bytes can hold", h.width,
                           h.height, raw, bytes.size()));
  const std::size_t row_bytes = png_get_rowbytes(s.png, s.info);
  std::vector<std::uint8_t> pixels(row_bytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = pixels.data() + y * row_bytes;
  if (!read_rows(s.png, s.info, rows.data())) throw fail(src.message);

  png_colorp palette = nullptr;
  int palette_size = 0;
  if (h.colour == PNG_COLOR_TYPE_PALETTE && png_get_PLTE(s.png, s.info, &palette, &palette_size) == 0)
    throw fail("palette image without PLTE");

  GrayImage img;
  img.width = static_cast<int>(h.width);
  img.height = static_cast<int>(h.height);
  img.maxval = h.colour == PNG_COLOR_TYPE_PALETTE ? 255 : (1 << h.depth) - 1;
  img.pixels.assign(static_cast<std::size_t>(h.width) * h.height, 0);
  const bool wide = h.depth == 16;
  for (png_uint_32 y = 0; y < h.height; ++y) {
    const std::uint8_t* row = rows[y];
    const auto sample = [&](std::size_t i) -> unsigned { return wide ? (row[2 * i] << 8) | row[2 * i + 1] : row[i]; };
    for (png_uint_32 x = 0; x < h.width; ++x) {
      const std::size_t c0 = static_cast<std::size_t>(x) * channels;
      unsigned v;
      if (h.colour == PNG_COLOR_TYPE_PALETTE) {
        const unsigned idx = sample(c0);
        if (idx >= static_cast<unsigned>(palette_size)) throw fail(fmt::format("palette index {} out of range", idx));
        v = (palette[idx].red + palette[idx].green + palette[idx].blue + 1) / 3;
      } else if (channels >= 3) {
        v = (sample(c0) + sample(c0 + 1) + sample(c0 + 2) + 1) / 3;  // mean of R, G, B (alpha ignored)
      } else {
        v = sample(c0);  // grey (alpha ignored)
      }
      img.pixels[static_cast<std::size_t>(y) * h.width + x] = static_cast<std::uint16_t>(v);
    }
  }
  return img;
}

}  // namespace canopy::map_detail
