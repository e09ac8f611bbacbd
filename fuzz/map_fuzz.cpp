// libFuzzer target: canopy::load_map (MPL/JPS YAML, ROS map_server YAML + PGM image, canopy
// world YAML told apart by content) and the format-specific readers.
//
// Input layout: the YAML file, optionally followed by the separator line "#%IMAGE%" and the
// bytes of the image file `map.pgm` next to it (seeds name it with `image: map.pgm`).
// A map read as MPL YAML must write and read back to the same cells.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "canopy/map/io.hpp"
#include "fuzz_util.hpp"

namespace {

constexpr std::string_view kSeparator = "\n#%IMAGE%\n";

void check_round_trip(const canopy::MapData& m) {
  if (m.grid.cells().size() > 20000) return;
  const std::string out = (canopy_fuzz::scratch_dir() / "roundtrip.yaml").string();
  canopy::write_mpl_yaml(m.grid, out, m.start, m.goal);
  canopy::MapData back;
  try {
    back = canopy::read_mpl_yaml(out);
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("a written MPL map does not read back", e.what());
  }
  if (back.grid.cells() != m.grid.cells() || back.grid.size() != m.grid.size() ||
      back.grid.resolution() != m.grid.resolution() || back.grid.origin() != m.grid.origin())
    canopy_fuzz::property_failed("MPL round trip", "grid differs");
}

/// Known limit, not a reader bug (docs/fuzzing.md): a world is rasterised at the resolution
/// the caller asks for, and OccupancyGrid accepts up to 2^34 cells, so a few bytes of world
/// bounds can ask for gigabytes. Worlds whose raster would exceed 2^24 cells skip load_map.
bool world_too_large_to_rasterise(const std::string& text, double resolution) {
  canopy::World w;
  try {
    w = canopy::parse_world(text, "probe");
  } catch (const canopy::Error&) {
    return false;
  }
  double cells = 1;
  for (int k = 0; k < w.dim; ++k) cells *= std::ceil((w.upper[k] - w.lower[k]) / resolution);
  return !(cells <= double(1 << 24));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const auto sep = all.find(kSeparator);
  const std::string_view yaml = all.substr(0, sep);
  const std::string yaml_path = canopy_fuzz::write_scratch("map.yaml", yaml.data(), yaml.size());
  if (sep != std::string_view::npos) {
    const std::string_view image = all.substr(sep + kSeparator.size());
    canopy_fuzz::write_scratch("map.pgm", image.data(), image.size());
  } else {
    canopy_fuzz::remove_scratch("map.pgm");
  }
  constexpr double kWorldResolution = 0.5;
  try {
    if (world_too_large_to_rasterise(std::string(yaml), kWorldResolution)) return 0;
    const canopy::MapData m = canopy::load_map(yaml_path, kWorldResolution);
    if (m.grid.dim() != 2 && m.grid.dim() != 3) canopy_fuzz::property_failed("load_map", "grid of bad dimension");
    check_round_trip(m);
  } catch (const canopy::Error&) {
  }
  try {
    (void)canopy::read_mpl_yaml(yaml_path);
  } catch (const canopy::Error&) {
  }
  try {
    (void)canopy::read_map_server(yaml_path);
  } catch (const canopy::Error&) {
  }
  return 0;
}
