#pragma once
/// @file Readers and writers of the maps canopy reads (docs/formats.md, "Maps read by
/// canopy"): the MPL / JPS YAML map, ROS map_server maps (YAML + PGM/PNG), and canopy worlds.
#include <optional>
#include <string>

#include "canopy/map/occupancy_grid.hpp"
#include "canopy/map/world.hpp"

namespace canopy {

struct MapData {
  OccupancyGrid grid;
  std::optional<VecX> start, goal;
  std::string kind;  ///< "mpl" | "map_server" | "world"
  std::optional<World> world;  ///< set for kind == "world"
};

/// Loads any map, telling the formats apart by content: a YAML sequence of one-key maps with
/// `data` is MPL/JPS; a mapping with `image` is a ROS map_server map; a mapping with
/// `bounds` (and obstacles) is a canopy world, rasterised at `world_resolution`. Throws
/// FormatError naming file, field and problem otherwise. The grid gets the default policy
/// (unknown and outside occupied). Note: MPL files mark unknown as -1, and some (e.g. the
/// authors' corridor.yaml) use -1 for all non-occupied space.
MapData load_map(const std::string& path, double world_resolution = 0.1);

/// MPL / JPS YAML: a list of one-key maps start, goal (optional), origin, dim, resolution,
/// data (x-fastest; 100 occupied, 0 free, -1 unknown). Any other value is rejected.
MapData read_mpl_yaml(const std::string& path);
void write_mpl_yaml(const OccupancyGrid& grid, const std::string& path, const std::optional<VecX>& start = std::nullopt,
                    const std::optional<VecX>& goal = std::nullopt);

/// ROS map_server YAML (image, resolution, origin [x, y, yaw = 0], negate, occupied_thresh,
/// free_thresh, mode trinary) naming a PGM (P2/P5, 8 or 16 bit) or PNG image relative to the
/// YAML file. 2D only.
MapData read_map_server(const std::string& path);
/// Writes `yaml_path` and the PGM (P5) image `image_path` (default: the YAML path with
/// extension .pgm) as map_saver does: occupied 0, free 254, unknown 205, thresholds 0.65 /
/// 0.196. 2D grids only.
void write_map_server(const OccupancyGrid& grid, const std::string& yaml_path, const std::string& image_path = "");

/// 8/16-bit greyscale image, row 0 at the top.
struct GrayImage {
  int width = 0, height = 0, maxval = 255;
  std::vector<std::uint16_t> pixels;  ///< row-major, row 0 first
};
/// Reads PGM (P2/P5) or PNG (greyscale, RGB(A): mean of the colour channels; alpha ignored);
/// FormatError on anything else.
GrayImage read_image(const std::string& path);
void write_pgm(const GrayImage& image, const std::string& path);

}  // namespace canopy
