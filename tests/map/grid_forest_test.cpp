// Forest statistics measured on occupancy grids (canopy/map/grid_forest.hpp) against worlds of
// known trunks, and on the authors' forest map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "canopy/map/grid_forest.hpp"
#include "canopy/map/io.hpp"
#include "canopy/map/world.hpp"

namespace canopy {
namespace {

VecX v2(double x, double y) { return VecX(Eigen::Vector2d(x, y)); }

/// A 20 x 10 m world with three trunks, one of them cut by the lower wall.
World three_trunks() {
  World w;
  w.lower = v2(0, 0);
  w.upper = v2(20, 10);
  w.trees = {{5.0, 5.0, 1.0}, {9.0, 6.0, 0.5}, {14.0, 0.6, 0.8}};
  return w;
}

/// The raster of `w` with walls `thickness` cells thick on every side.
OccupancyGrid with_walls(const World& w, double res, int thickness) {
  OccupancyGrid g = rasterize(w, res);
  for (int j = 0; j < g.size()[1]; ++j)
    for (int i = 0; i < g.size()[0]; ++i)
      if (i < thickness || j < thickness || i >= g.size()[0] - thickness || j >= g.size()[1] - thickness)
        g.set({i, j, 0}, Cell::occupied);
  return g;
}

TEST(GridForest, RecoversTrunksWallsAndGaps) {
  const World w = three_trunks();
  const double res = 0.05;
  const GridForest f = measure_grid_forest(with_walls(w, res, 4));
  EXPECT_EQ(f.walls, (std::array<int, 4>{4, 4, 4, 4}));
  EXPECT_NEAR(f.lower[0], 0.2, 1e-12);
  EXPECT_NEAR(f.upper[1], 9.8, 1e-12);
  ASSERT_EQ(f.trunks.size(), 3u);
  // In order of their lowest cell: the cut trunk at y = 0.6 first.
  const GridTrunk& cut = f.trunks[0];
  EXPECT_TRUE(cut.cut);
  EXPECT_NEAR(cut.disc.radius, 0.8, res);
  EXPECT_NEAR(cut.disc.x, 14.0, res);
  EXPECT_NEAR(cut.disc.y, 0.6, res);  // from its free side, not its centroid
  for (std::size_t k = 1; k < 3; ++k) {
    const GridTrunk& t = f.trunks[k];
    const Cylinder& truth = w.trees[k - 1];
    EXPECT_FALSE(t.cut);
    EXPECT_NEAR(t.disc.radius, truth.radius, res) << k;
    EXPECT_NEAR(t.disc.x, truth.x, res / 2) << k;
    EXPECT_NEAR(t.disc.y, truth.y, res / 2) << k;
  }
  // Gaps and density of the measured discs against the exact ones.
  const std::vector<double> exact = nearest_gaps(w.trees);
  ASSERT_EQ(f.gaps.size(), 3u);
  EXPECT_NEAR(f.gaps[1], exact[0], 2 * res);
  EXPECT_NEAR(f.gaps[2], exact[1], 2 * res);
  EXPECT_NEAR(f.stats.density, 3 / (19.6 * 9.6), 1e-12);
  // The band spans the discs: x from 5 - 1 to 14 + 0.8.
  EXPECT_NEAR(f.band_x_min, 4.0, res);
  EXPECT_NEAR(f.band_x_max, 14.8, res);
  // Covered: the occupied cells inside the walls (the conservative raster exceeds the discs' area).
  const double area = M_PI * (1.0 + 0.25 + 0.64) - 0.5 * (0.8 * 0.8 * (M_PI / 2));  // the cut trunk loses < half
  EXPECT_GT(f.covered_fraction * 19.6 * 9.6, 0.9 * area);
  EXPECT_LT(f.covered_fraction * 19.6 * 9.6, 1.3 * M_PI * (1.0 + 0.25 + 0.64));
}

TEST(GridForest, EmptyAndWallOnlyGrids) {
  World w;
  w.lower = v2(0, 0);
  w.upper = v2(4, 2);
  const GridForest free = measure_grid_forest(rasterize(w, 0.1));
  EXPECT_EQ(free.walls, (std::array<int, 4>{0, 0, 0, 0}));
  EXPECT_TRUE(free.trunks.empty());
  EXPECT_EQ(free.covered_fraction, 0);
  const GridForest walls = measure_grid_forest(with_walls(w, 0.1, 30));
  EXPECT_TRUE(walls.trunks.empty());
  OccupancyGrid g3(3, VecX::Zero(3), 0.1, {4, 4, 4});
  EXPECT_THROW(measure_grid_forest(g3), InvalidArgument);
}

TEST(GridForest, NearestGapsAreTheTermsOfTheCorridorWidth) {
  const World w = three_trunks();
  const std::vector<double> g = nearest_gaps(w.trees);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_NEAR(g[0], std::hypot(4.0, 1.0) - 1.5, 1e-12);
  EXPECT_NEAR(g[1], std::hypot(4.0, 1.0) - 1.5, 1e-12);
  EXPECT_NEAR(g[2], std::hypot(5.0, 5.4) - 1.3, 1e-12);
  double mean = 0;
  for (double x : g) mean += x / 3;
  EXPECT_NEAR(forest_stats(w).corridor_width, mean, 1e-12);
  EXPECT_TRUE(nearest_gaps({{0, 0, 1}}).empty());
}

// The authors' forest map (docs/results.md, "The authors' forest map, measured").
TEST(GridForest, TheAuthorsForestMap) {
  const std::string path = std::string(CANOPY_REFERENCE_DIR) + "/trees_dispersion_0.6.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference file absent: " << path;
  const GridForest f = measure_grid_forest(load_map(path).grid);
  EXPECT_EQ(f.walls, (std::array<int, 4>{5, 6, 6, 5}));
  EXPECT_EQ(f.trunks.size(), 34u);
  for (const auto& t : f.trunks) EXPECT_NEAR(t.disc.radius, 1.0, 1e-9);
  EXPECT_NEAR(f.band_stats.density, 0.0903, 5e-4);
  EXPECT_NEAR(f.band_covered_fraction, 0.272, 5e-3);
  EXPECT_NEAR(*std::min_element(f.gaps.begin(), f.gaps.end()), 0.67, 0.01);
}

}  // namespace
}  // namespace canopy
