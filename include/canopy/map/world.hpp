#pragma once
/// @file canopy world descriptions: bounds and exact obstacles (vertical cylinders = tree
/// trunks, axis-aligned boxes), their file format (docs/formats.md, "canopy world (YAML)"),
/// rasterisation into occupancy grids and exact geometric collision queries (the simulator's
/// ground truth).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canopy/map/occupancy_grid.hpp"

namespace canopy {

/// A vertical tree trunk at (x, y) of the given radius, spanning the world's full height.
struct Cylinder {
  double x = 0, y = 0, radius = 0;
};

/// An axis-aligned box; lower and upper have the world's dimension.
struct Box {
  VecX lower, upper;
};

/// Density statistics of the trees of a world or of one region of it.
///  - density = trees / area (trees per m^2; area is the region's xy area);
///  - mean_free_path = 1 / (density * mean trunk diameter) (the kinetic-theory mean free
///    path of a straight line through a forest of that density), kInf without trees;
///  - corridor_width = mean over trees of (distance to the nearest other tree centre minus
///    both radii), the paper's average corridor width (8.13 m sparse, 1.91 m dense);
///    kInf with fewer than 2 trees. For a region, only trees whose centres lie in it count,
///    as trees and as neighbours.
struct ForestStats {
  std::size_t trees = 0;
  double area = 0;
  double density = 0;
  double mean_radius = 0;
  double mean_free_path = kInf;
  double corridor_width = kInf;
};

/// One region along the mission axis (x) with its measured statistics.
struct RegionStats {
  double x_min = 0, x_max = 0;
  ForestStats stats;
};

struct World {
  int dim = 2;
  VecX lower = VecX::Zero(2), upper = VecX::Zero(2);
  std::vector<Cylinder> trees;
  std::vector<Box> boxes;
  std::optional<VecX> start, goal;
  std::uint64_t seed = 0;
  /// The generator config that produced the world, as YAML text ("" when hand-written).
  std::string generator;
  /// Measured statistics per density region, as recorded by the generator.
  std::vector<RegionStats> regions;

  /// Throws InvalidArgument naming the problem: dim not 2/3, bounds of the wrong size,
  /// non-finite or empty, obstacles of the wrong size/non-finite/negative radius, start or
  /// goal of the wrong size.
  void validate() const;
};

/// Reads a canopy world file; throws FormatError "file: field: problem".
World read_world(const std::string& path);
/// Parses a canopy world from YAML text (`file` only names it in errors).
World parse_world(const std::string& text, const std::string& file = "<world>");
/// Writes a canopy world file (exactly round-trips through read_world); throws Error when
/// the file cannot be written.
void write_world(const World& world, const std::string& path);
std::string world_to_yaml(const World& world);

/// Occupancy grid of the world at `resolution`: origin = lower, size = ceil((upper - lower)
/// / resolution) (to 1e-9 relative), a cell is occupied when an obstacle intersects the
/// closed cell (conservative), free otherwise. Cells beyond `upper` (when the extent is not
/// a multiple of the resolution) are occupied, being outside the world.
OccupancyGrid rasterize(const World& world, double resolution);

/// Signed distance from p to the nearest obstacle surface (negative inside one); kInf when
/// the world has no obstacles. Cylinders span the full height: in 3D their distance is
/// measured in xy.
double obstacle_distance(const World& world, const VecX& p);

/// Exact ground truth: true when a ball of `radius` centred at p intersects an obstacle
/// (obstacle_distance(p) < radius), or p lies outside the world bounds, or p is not finite
/// or of the wrong size.
bool world_collides(const World& world, const VecX& p, double radius);

/// Statistics of all trees of the world over its whole xy area.
ForestStats forest_stats(const World& world);
/// Statistics of the trees whose centres have x in [x_min, x_max) (area = that strip).
ForestStats forest_stats(const World& world, double x_min, double x_max);
/// The same statistics for a bare list of trees over a given area.
ForestStats forest_stats(const std::vector<Cylinder>& trees, double area);
/// Per tree, the distance from its centre to the nearest other centre minus both radii (the
/// terms whose mean is ForestStats::corridor_width), in the order of `trees`; empty with fewer
/// than 2 trees.
std::vector<double> nearest_gaps(const std::vector<Cylinder>& trees);

}  // namespace canopy
