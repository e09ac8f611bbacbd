// Inflation against brute force on seeded random grids, and the distance transform.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "canopy/map/inflate.hpp"

namespace canopy {
namespace {

OccupancyGrid random_grid(std::mt19937_64& rng, int dim, double p_occ, double p_unk) {
  std::uniform_int_distribution<int> n(1, dim == 2 ? 24 : 9);
  CellIndex size{n(rng), n(rng), dim == 3 ? n(rng) : 1};
  VecX origin(dim);
  for (int k = 0; k < dim; ++k) origin[k] = std::uniform_real_distribution<double>(-5, 5)(rng);
  const double res = std::uniform_real_distribution<double>(0.05, 0.5)(rng);
  OccupancyGrid g(dim, origin, res, size);
  std::uniform_real_distribution<double> u(0, 1);
  for (auto& c : g.cells()) {
    const double x = u(rng);
    c = static_cast<std::uint8_t>(x < p_occ ? Cell::occupied : x < p_occ + p_unk ? Cell::unknown : Cell::free);
  }
  return g;
}

/// Smallest distance between closed cells a and b, in metres.
double cell_gap(const CellIndex& a, const CellIndex& b, int dim, double res) {
  double s = 0;
  for (int k = 0; k < dim; ++k) {
    const double g = std::max(0, std::abs(a[k] - b[k]) - 1);
    s += g * g;
  }
  return std::sqrt(s) * res;
}

Cell brute_force(const OccupancyGrid& g, const CellIndex& c, double radius) {
  const int dim = g.dim();
  const auto& size = g.size();
  bool occ = g.at(c) == Cell::occupied, unk = g.at(c) == Cell::unknown;
  // Scan a box wide enough to contain every cell within radius, including outside cells.
  const int reach = static_cast<int>(std::ceil(radius / g.resolution())) + 2;
  CellIndex lo{0, 0, 0}, hi{0, 0, 0};
  for (int k = 0; k < dim; ++k) lo[k] = c[k] - reach, hi[k] = c[k] + reach;
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const CellIndex b{x, y, z};
        if (cell_gap(c, b, dim, g.resolution()) >= radius) continue;
        if (!g.in_bounds(b)) {
          occ = occ || g.policy().outside_is_occupied;
        } else if (g.at(b) == Cell::occupied) {
          occ = true;
        } else if (g.at(b) == Cell::unknown && g.policy().unknown_is_occupied) {
          unk = true;
        }
      }
  (void)size;
  return occ ? Cell::occupied : unk ? Cell::unknown : Cell::free;
}

TEST(Inflate, MatchesBruteForceOnRandomGrids) {
  std::mt19937_64 rng(20261213);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int dim = trial % 3 == 2 ? 3 : 2;
    OccupancyGrid g = random_grid(rng, dim, std::uniform_real_distribution<double>(0, 0.15)(rng),
                                  std::uniform_real_distribution<double>(0, 0.1)(rng));
    g.policy().unknown_is_occupied = trial % 2 == 0;
    g.policy().outside_is_occupied = trial % 4 < 2;
    const double radius = std::uniform_real_distribution<double>(0.01, 4.0)(rng) * g.resolution();
    const OccupancyGrid inf = inflate(g, radius);
    ASSERT_EQ(inf.size(), g.size());
    ASSERT_EQ(inf.resolution(), g.resolution());
    ASSERT_EQ(inf.policy().unknown_is_occupied, g.policy().unknown_is_occupied);
    for (std::size_t i = 0; i < g.num_cells(); ++i) {
      const CellIndex c = g.unlinear(i);
      ASSERT_EQ(inf.at(c), brute_force(g, c, radius))
          << "trial " << trial << " cell " << c[0] << "," << c[1] << "," << c[2] << " radius " << radius;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(Inflate, PointQueryIsConservativeForDiscs) {
  // Any point of a free inflated cell has a disc of `radius` clear of occupied cells.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    OccupancyGrid g = random_grid(rng, 2, 0.05, 0);
    g.policy().outside_is_occupied = false;
    const double radius = std::uniform_real_distribution<double>(0.1, 3.0)(rng) * g.resolution();
    const OccupancyGrid inf = inflate(g, radius);
    std::uniform_real_distribution<double> ux(g.origin()[0], g.upper()[0]), uy(g.origin()[1], g.upper()[1]);
    for (int s = 0; s < 200; ++s) {
      VecX p(2);
      p << ux(rng), uy(rng);
      if (inf.blocked(p)) continue;
      for (std::size_t i = 0; i < g.num_cells(); ++i) {
        if (g.cells()[i] != static_cast<std::uint8_t>(Cell::occupied)) continue;
        const VecX c = g.cell_center(g.unlinear(i));
        const double h = g.resolution() / 2;
        const double dx = std::max(0.0, std::abs(p[0] - c[0]) - h), dy = std::max(0.0, std::abs(p[1] - c[1]) - h);
        ASSERT_GE(std::hypot(dx, dy), radius * (1 - 1e-9));
      }
    }
  }
}

TEST(Inflate, ZeroRadiusIsIdentityAndNegativeRejected) {
  std::mt19937_64 rng(3);
  const OccupancyGrid g = random_grid(rng, 2, 0.2, 0.2);
  EXPECT_EQ(inflate(g, 0).cells(), g.cells());
  EXPECT_THROW(inflate(g, -1), InvalidArgument);
  EXPECT_THROW(inflate(g, std::nan("")), InvalidArgument);
}

TEST(Inflate, SingleObstacleGrowsToDisc) {
  VecX o(2);
  o << -1, -1;
  OccupancyGrid g(2, o, 0.1, {41, 41, 1});
  g.policy().outside_is_occupied = false;
  g.set({20, 20, 0}, Cell::occupied);
  const OccupancyGrid inf = inflate(g, 0.25);
  // Gap along an axis from cell 20 to 23 is 2 cells = 0.2 < 0.25; to 24 is 0.3.
  EXPECT_EQ(inf.at({23, 20, 0}), Cell::occupied);
  EXPECT_EQ(inf.at({24, 20, 0}), Cell::free);
  // Diagonal (22, 22): gap sqrt(1+1)*0.1 = 0.141 < 0.25; (23, 23): sqrt(8)*0.1 = 0.283.
  EXPECT_EQ(inf.at({22, 22, 0}), Cell::occupied);
  EXPECT_EQ(inf.at({23, 23, 0}), Cell::free);
}

TEST(Inflate, UnknownStaysDistinguishable) {
  VecX o = VecX::Zero(2);
  OccupancyGrid g(2, o, 1.0, {10, 1, 1});
  g.policy().outside_is_occupied = false;
  g.set({2, 0, 0}, Cell::occupied);
  g.set({7, 0, 0}, Cell::unknown);
  const OccupancyGrid inf = inflate(g, 1.5);  // reaches 2 cells on each side
  EXPECT_EQ(inf.at({4, 0, 0}), Cell::occupied);
  EXPECT_EQ(inf.at({5, 0, 0}), Cell::unknown);
  EXPECT_EQ(inf.at({9, 0, 0}), Cell::unknown);
  g.policy().unknown_is_occupied = false;
  const OccupancyGrid free_unknown = inflate(g, 1.5);
  EXPECT_EQ(free_unknown.at({5, 0, 0}), Cell::free);
  EXPECT_EQ(free_unknown.at({7, 0, 0}), Cell::unknown);
  EXPECT_FALSE(free_unknown.blocked(VecX(Eigen::Vector2d(7.5, 0.5))));
}

TEST(DistanceTransform, MatchesBruteForce) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    std::uniform_int_distribution<int> n(1, 12);
    const CellIndex size{n(rng), n(rng), trial % 2 ? n(rng) : 1};
    const std::size_t cells = static_cast<std::size_t>(size[0]) * size[1] * size[2];
    std::vector<std::uint8_t> seed(cells);
    for (auto& s : seed) s = std::uniform_real_distribution<double>(0, 1)(rng) < 0.05;
    const auto d = squared_distance_transform(seed, size);
    for (std::size_t i = 0; i < cells; ++i) {
      const int x = static_cast<int>(i % size[0]), y = static_cast<int>(i / size[0] % size[1]),
                z = static_cast<int>(i / size[0] / size[1]);
      double best = kInf;
      for (std::size_t j = 0; j < cells; ++j) {
        if (!seed[j]) continue;
        const int a = static_cast<int>(j % size[0]), b = static_cast<int>(j / size[0] % size[1]),
                  c = static_cast<int>(j / size[0] / size[1]);
        best = std::min(best, static_cast<double>((x - a) * (x - a) + (y - b) * (y - b) + (z - c) * (z - c)));
      }
      ASSERT_EQ(d[i], best);
    }
  }
}

TEST(Clearance, DistanceToNearestBlockedAndBorder) {
  OccupancyGrid g(2, VecX::Zero(2), 0.5, {10, 10, 1});
  g.set({5, 5, 0}, Cell::occupied);
  const auto c = clearance_map(g);
  EXPECT_DOUBLE_EQ(c[g.linear({5, 5, 0})], 0.0);
  EXPECT_DOUBLE_EQ(c[g.linear({5, 7, 0})], 1.0);
  EXPECT_DOUBLE_EQ(c[g.linear({0, 0, 0})], 0.5);  // border: centre to the outside cell centre
  g.policy().outside_is_occupied = false;
  EXPECT_DOUBLE_EQ(clearance_map(g)[g.linear({0, 0, 0})], 0.5 * std::sqrt(50.0));
}


// The field's radius at p against brute force: the stored radius never exceeds the true
// distance from any point of p's cell to a blocked cell (or the outside), and is tight to
// within one rounding of the box-to-box gap.
TEST(ClearanceField, RadiusIsTheBoxGapToTheNearestBlockedCell) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    const int dim = trial % 3 == 2 ? 3 : 2;
    OccupancyGrid g = random_grid(rng, dim, 0.08, 0.04);
    g.policy().unknown_is_occupied = trial % 2 == 0;
    g.policy().outside_is_occupied = trial % 4 != 3;
    const ClearanceField f(g);
    ASSERT_TRUE(f.matches(g));
    const auto& size = g.size();
    for (std::size_t i = 0; i < g.num_cells(); ++i) {
      const CellIndex c = g.unlinear(i);
      const double r = f.radius(g.cell_center(c));
      if (g.blocked(c)) {
        EXPECT_EQ(r, -1.0);
        continue;
      }
      double best = kInf;
      for (std::size_t j = 0; j < g.num_cells(); ++j)
        if (g.blocked(g.unlinear(j))) best = std::min(best, cell_gap(c, g.unlinear(j), dim, g.resolution()));
      if (g.policy().outside_is_occupied)
        for (int k = 0; k < dim; ++k)
          best = std::min(best, g.resolution() * std::min(c[k], size[k] - 1 - c[k]));
      if (!std::isfinite(best)) {
        EXPECT_GT(r, 1e20);
        continue;
      }
      ASSERT_LE(r, best) << "trial " << trial << " cell " << i;
      ASSERT_GE(r, best * (1 - 1e-5) - 1e-9) << "trial " << trial << " cell " << i;
    }
  }
}

TEST(ClearanceField, OutsideAndNonFinitePoints) {
  OccupancyGrid g(2, VecX::Zero(2), 0.5, {10, 10, 1});
  const ClearanceField f(g);
  VecX out(2);
  out << -0.1, 2.0;
  EXPECT_EQ(f.radius(out), -1.0);
  VecX nan(2);
  nan << std::nan(""), 1.0;
  EXPECT_EQ(f.radius(nan), -1.0);
  VecX mid(2);
  mid << 2.6, 2.6;  // cell (5, 5): 4 whole cells to the outside on each side
  EXPECT_NEAR(f.radius(mid), 2.0, 1e-5);
  g.policy().outside_is_occupied = false;
  const ClearanceField open(g);
  EXPECT_EQ(open.radius(out), 0.0);  // free, but nothing is guaranteed around it
  EXPECT_GT(open.radius(mid), 1e20);  // no blocked cell anywhere
  EXPECT_FALSE(ClearanceField().matches(g));
  OccupancyGrid other(2, VecX::Zero(2), 0.25, {10, 10, 1});
  EXPECT_FALSE(f.matches(other));
}

}  // namespace
}  // namespace canopy
