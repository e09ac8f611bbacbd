#include "canopy/map/grid_forest.hpp"

#include <algorithm>
#include <cmath>

#include "canopy/core/error.hpp"

namespace canopy {

double covered_fraction(const OccupancyGrid& g, double x_min, double x_max) {
  const double res = g.resolution(), x0 = g.origin()[0];
  std::size_t cells = 0, occupied = 0;
  for (int i = 0; i < g.size()[0]; ++i) {
    const double x = x0 + (i + 0.5) * res;
    if (x < x_min || x >= x_max) continue;
    for (int k = 0; k < g.size()[2]; ++k)
      for (int j = 0; j < g.size()[1]; ++j) {
        ++cells;
        occupied += g.at({i, j, k}) == Cell::occupied;
      }
  }
  return cells ? static_cast<double>(occupied) / static_cast<double>(cells) : 0.0;
}

GridForest measure_grid_forest(const OccupancyGrid& g) {
  if (g.dim() != 2) throw InvalidArgument("measure_grid_forest: needs a 2D grid");
  const int nx = g.size()[0], ny = g.size()[1];
  const double res = g.resolution();
  auto occupied = [&](int i, int j) { return g.at({i, j, 0}) == Cell::occupied; };
  auto full_column = [&](int i, int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      if (!occupied(i, j)) return false;
    return true;
  };
  auto full_row = [&](int j, int i0, int i1) {
    for (int i = i0; i < i1; ++i)
      if (!occupied(i, j)) return false;
    return true;
  };
  // Peel the walls: fully occupied columns and rows at the border, alternately, until none is left.
  int i0 = 0, i1 = nx, j0 = 0, j1 = ny;
  for (bool peeled = true; peeled && i0 < i1 && j0 < j1;) {
    peeled = false;
    if (i0 < i1 && full_column(i0, j0, j1)) ++i0, peeled = true;
    if (i0 < i1 && full_column(i1 - 1, j0, j1)) --i1, peeled = true;
    if (j0 < j1 && full_row(j0, i0, i1)) ++j0, peeled = true;
    if (j0 < j1 && full_row(j1 - 1, i0, i1)) --j1, peeled = true;
  }
  GridForest f;
  f.walls = {i0, nx - i1, j0, ny - j1};
  const double ox = g.origin()[0], oy = g.origin()[1];
  f.lower = VecX::Zero(2);
  f.upper = VecX::Zero(2);
  f.lower[0] = ox + i0 * res, f.lower[1] = oy + j0 * res;
  f.upper[0] = ox + i1 * res, f.upper[1] = oy + j1 * res;
  if (i0 >= i1 || j0 >= j1) return f;

  // 8-connected components inside the walls.
  const int w = i1 - i0, h = j1 - j0;
  std::vector<int> label(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1);
  auto at = [&](int i, int j) -> int& { return label[static_cast<std::size_t>(j - j0) * w + (i - i0)]; };
  std::size_t occupied_inside = 0;
  std::vector<std::pair<int, int>> stack;
  for (int j = j0; j < j1; ++j) {
    for (int i = i0; i < i1; ++i) {
      if (!occupied(i, j)) continue;
      ++occupied_inside;
      if (at(i, j) >= 0) continue;
      const int id = static_cast<int>(f.trunks.size());
      int lo_i = i, hi_i = i, lo_j = j, hi_j = j;
      std::size_t cells = 0;
      stack.assign(1, {i, j});
      at(i, j) = id;
      while (!stack.empty()) {
        const auto [ci, cj] = stack.back();
        stack.pop_back();
        ++cells;
        lo_i = std::min(lo_i, ci), hi_i = std::max(hi_i, ci), lo_j = std::min(lo_j, cj), hi_j = std::max(hi_j, cj);
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = ci + di, b = cj + dj;
            if (a < i0 || a >= i1 || b < j0 || b >= j1 || !occupied(a, b) || at(a, b) >= 0) continue;
            at(a, b) = id;
            stack.push_back({a, b});
          }
      }
      GridTrunk t;
      t.cells = cells;
      const double ex = (hi_i - lo_i + 1) * res, ey = (hi_j - lo_j + 1) * res;
      const double r = std::max(0.5 * res, (std::max(ex, ey) - res) / 2);
      // Centre on one axis: the box centre, or r + res/2 from the free side when cut.
      auto centre = [&](int lo, int hi, int min_index, int max_index, double origin) {
        const double lo_x = origin + lo * res, hi_x = origin + (hi + 1) * res;
        const bool cut_lo = lo == min_index, cut_hi = hi == max_index - 1;
        if (cut_lo && !cut_hi) return hi_x - res / 2 - r;
        if (cut_hi && !cut_lo) return lo_x + res / 2 + r;
        return (lo_x + hi_x) / 2;
      };
      t.cut = lo_i == i0 || hi_i == i1 - 1 || lo_j == j0 || hi_j == j1 - 1;
      t.disc = {centre(lo_i, hi_i, i0, i1, ox), centre(lo_j, hi_j, j0, j1, oy), r};
      f.trunks.push_back(t);
    }
  }
  f.covered_fraction = static_cast<double>(occupied_inside) / (static_cast<double>(w) * h);

  std::vector<Cylinder> discs;
  for (const auto& t : f.trunks) discs.push_back(t.disc);
  const double width = f.upper[1] - f.lower[1];
  f.stats = forest_stats(discs, (f.upper[0] - f.lower[0]) * width);
  f.gaps = nearest_gaps(discs);
  if (discs.empty()) return f;
  f.band_x_min = f.upper[0];
  f.band_x_max = f.lower[0];
  for (const auto& d : discs) {
    f.band_x_min = std::min(f.band_x_min, std::max(f.lower[0], d.x - d.radius));
    f.band_x_max = std::max(f.band_x_max, std::min(f.upper[0], d.x + d.radius));
  }
  f.band_stats = forest_stats(discs, (f.band_x_max - f.band_x_min) * width);
  // Covered fraction of the band, inside the walls.
  std::size_t cells = 0, occ = 0;
  for (int i = i0; i < i1; ++i) {
    const double x = ox + (i + 0.5) * res;
    if (x < f.band_x_min || x >= f.band_x_max) continue;
    for (int j = j0; j < j1; ++j) ++cells, occ += occupied(i, j);
  }
  f.band_covered_fraction = cells ? static_cast<double>(occ) / static_cast<double>(cells) : 0.0;
  return f;
}

}  // namespace canopy
