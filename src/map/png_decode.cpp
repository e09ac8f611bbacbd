#include "png_decode.hpp"

#include "canopy/core/error.hpp"

namespace canopy::map_detail {

GrayImage decode_png(const std::string&, const std::string& file) {
  throw FormatError(file, "", "PNG images are not supported yet; convert to PGM");
}

}  // namespace canopy::map_detail
