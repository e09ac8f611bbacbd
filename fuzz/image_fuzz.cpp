// libFuzzer target: canopy::read_image (PGM P2/P5 8/16-bit, PNG) on a file.
// An accepted image must be consistent (size, maxval, every pixel <= maxval).
#include <cstdint>
#include <string>

#include "canopy/map/io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = canopy_fuzz::write_scratch("image.pgm", reinterpret_cast<const char*>(data), size);
  try {
    const canopy::GrayImage img = canopy::read_image(path);
    if (img.width <= 0 || img.height <= 0 || img.maxval <= 0 || img.maxval > 65535 ||
        img.pixels.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height))
      canopy_fuzz::property_failed("read_image", "inconsistent image");
    for (auto v : img.pixels)
      if (v > img.maxval) canopy_fuzz::property_failed("read_image", "pixel above maxval");
  } catch (const canopy::Error&) {
  }
  return 0;
}
