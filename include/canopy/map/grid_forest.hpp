#pragma once
/// @file Forest statistics measured on an occupancy grid (a map with no exact geometry, such as
/// the authors' trees_dispersion_0.6.yaml), comparable with the exact ones of a canopy world
/// (ForestStats, world.hpp): the trunks are the connected components of occupied cells.
#include <array>
#include <cstddef>
#include <vector>

#include "canopy/map/occupancy_grid.hpp"
#include "canopy/map/world.hpp"

namespace canopy {

/// One trunk of a grid: an 8-connected component of occupied cells, read as the disc whose
/// conservative raster (every cell the disc touches) spans the component's larger extent E:
/// radius (E - resolution) / 2, centred in the component's bounding box, or — on an axis where
/// the component touches the walls or the map edge — that far from its free side.
struct GridTrunk {
  Cylinder disc;
  std::size_t cells = 0;
  bool cut = false;  ///< touches the walls or the map edge (its disc is estimated from the free side)
};

struct GridForest {
  /// Fully occupied rows and columns peeled off each side of the map (walls): x-, x+, y-, y+.
  std::array<int, 4> walls{0, 0, 0, 0};
  VecX lower, upper;  ///< the area inside the walls [m]
  std::vector<GridTrunk> trunks;  ///< in order of their lowest cell (x-fastest)
  double covered_fraction = 0;    ///< occupied cells inside the walls / cells inside the walls
  /// The band x in [band_x_min, band_x_max) the trunks' discs cover (clamped to the inside) [m].
  double band_x_min = 0, band_x_max = 0;
  double band_covered_fraction = 0;  ///< occupied fraction of the cells inside the walls and the band
  ForestStats stats;       ///< of the trunks' discs over the area inside the walls
  ForestStats band_stats;  ///< the same over the band
  std::vector<double> gaps;  ///< nearest_gaps of the trunks' discs
};

/// Measures the trunks of a 2D grid (occupied cells; unknown cells count as free). Throws
/// InvalidArgument for a 3D grid.
GridForest measure_grid_forest(const OccupancyGrid& grid);

/// Occupied fraction of the cells (2D or 3D) whose centres have x in [x_min, x_max); 0 when
/// there are none.
double covered_fraction(const OccupancyGrid& grid, double x_min, double x_max);

}  // namespace canopy
