#pragma once
// PNG decoding for map_server images, with libpng.
#include <string>

#include "canopy/map/io.hpp"

namespace canopy::map_detail {

/// Decodes a non-interlaced or Adam7 PNG of any colour type to greyscale (mean of R, G, B;
/// palette entries looked up; alpha ignored), keeping 16-bit depth. FormatError otherwise.
GrayImage decode_png(const std::string& bytes, const std::string& file);

}  // namespace canopy::map_detail
