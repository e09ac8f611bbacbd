#include "canopy/map/inflate.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace canopy {

namespace {

/// Felzenszwalb-Huttenlocher lower envelope of parabolas: d[q] = min_p (q - p)^2 + f[p] over
/// the sites p with finite f. `f` and `d` are strided views of length n; v, z are scratch.
void edt_1d(double* data, std::size_t n, std::size_t stride, std::vector<double>& f, std::vector<int>& v,
            std::vector<double>& z) {
  f.resize(n);
  v.resize(n);
  z.resize(n + 1);
  for (std::size_t q = 0; q < n; ++q) f[q] = data[q * stride];
  int k = -1;
  for (int q = 0; q < static_cast<int>(n); ++q) {
    if (!std::isfinite(f[q])) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    const double fq = f[q] + static_cast<double>(q) * q;
    while (true) {
      const int p = v[k];
      const double s = (fq - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s <= z[k]) {
        --k;  // never below 0: z[0] = -inf
        continue;
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = kInf;
      break;
    }
  }
  if (k < 0) return;  // no site: everything stays infinite
  int j = 0;
  for (int q = 0; q < static_cast<int>(n); ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    data[q * stride] = dq * dq + f[v[j]];
  }
}

/// Squared EDT in place (values: 0 at seeds, kInf elsewhere on input).
void edt_in_place(std::vector<double>& g, const CellIndex& size) {
  std::vector<double> f, z;
  std::vector<int> v;
  const std::size_t nx = size[0], ny = size[1], nz = size[2];
  const std::size_t strides[3] = {1, nx, nx * ny};
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t n = size[axis];
    if (n <= 1) continue;
    const std::size_t stride = strides[axis];
    // Iterate over all lines along `axis`.
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::size_t c[3] = {i, j, k};
          if (c[axis] != 0) continue;
          edt_1d(g.data() + i + nx * (j + ny * k), n, stride, f, v, z);
        }
  }
}

/// Marks every cell within one cell (Chebyshev) of a marked cell: separable max filter.
void dilate_box(std::vector<std::uint8_t>& m, const CellIndex& size) {
  const std::size_t nx = size[0], ny = size[1], nz = size[2];
  const std::size_t strides[3] = {1, nx, nx * ny};
  std::vector<std::uint8_t> line;
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t n = size[axis];
    if (n <= 1) continue;
    const std::size_t stride = strides[axis];
    line.resize(n);
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::size_t c[3] = {i, j, k};
          if (c[axis] != 0) continue;
          std::uint8_t* d = m.data() + i + nx * (j + ny * k);
          for (std::size_t q = 0; q < n; ++q) line[q] = d[q * stride];
          for (std::size_t q = 0; q < n; ++q) {
            std::uint8_t x = line[q];
            if (q > 0) x |= line[q - 1];
            if (q + 1 < n) x |= line[q + 1];
            d[q * stride] = x;
          }
        }
  }
}

/// Squared gap in cells^2 from every cell to the nearest cell with mark != 0 (closed boxes).
std::vector<double> squared_gap(std::vector<std::uint8_t> mark, const CellIndex& size) {
  // gap(c, b)^2 = min over b' in the 3^d box around b of |c - b'|^2: dilate, then EDT.
  dilate_box(mark, size);
  return squared_distance_transform(mark, size);
}

}  // namespace

std::vector<double> squared_distance_transform(const std::vector<std::uint8_t>& seed, const CellIndex& size) {
  const std::size_t n = static_cast<std::size_t>(size[0]) * size[1] * size[2];
  if (seed.size() != n) throw InvalidArgument(fmt::format("distance transform: {} seeds for {} cells", seed.size(), n));
  std::vector<double> g(n);
  for (std::size_t i = 0; i < n; ++i) g[i] = seed[i] ? 0.0 : kInf;
  edt_in_place(g, size);
  return g;
}

OccupancyGrid inflate(const OccupancyGrid& grid, double radius) {
  if (!(radius >= 0) || !std::isfinite(radius))
    throw InvalidArgument(fmt::format("inflation radius must be finite and >= 0, got {}", radius));
  OccupancyGrid out = grid;
  if (radius == 0 || grid.num_cells() == 0) return out;
  const CellIndex& size = grid.size();
  const std::size_t n = grid.num_cells();
  const auto& in = grid.cells();
  auto& cells = out.cells();
  // gap < radius  <=>  G < (radius / res)^2, ties (to 1e-9 relative) counted as reached.
  const double r_cells = radius / grid.resolution();
  const double threshold = r_cells * r_cells * (1 + 1e-9);
  const int dim = grid.dim();

  std::vector<std::uint8_t> mark(n);
  for (std::size_t i = 0; i < n; ++i) mark[i] = in[i] == static_cast<std::uint8_t>(Cell::occupied);
  const std::vector<double> occ = squared_gap(mark, size);

  std::vector<double> unk;
  if (grid.policy().unknown_is_occupied) {
    for (std::size_t i = 0; i < n; ++i) mark[i] = in[i] == static_cast<std::uint8_t>(Cell::unknown);
    unk = squared_gap(std::move(mark), size);
  }

  const bool outside = grid.policy().outside_is_occupied;
  for (std::size_t i = 0; i < n; ++i) {
    bool occupied = in[i] == static_cast<std::uint8_t>(Cell::occupied) || occ[i] < threshold;
    if (!occupied && outside) {
      // The nearest outside cell along axis k is at -1 or size[k]: gap = min(c, size - 1 - c).
      const CellIndex c = grid.unlinear(i);
      double g = kInf;
      for (int k = 0; k < dim; ++k) g = std::min(g, static_cast<double>(std::min(c[k], size[k] - 1 - c[k])));
      occupied = g * g < threshold;
    }
    if (occupied) {
      cells[i] = static_cast<std::uint8_t>(Cell::occupied);
    } else if (in[i] == static_cast<std::uint8_t>(Cell::unknown) || (!unk.empty() && unk[i] < threshold)) {
      cells[i] = static_cast<std::uint8_t>(Cell::unknown);
    } else {
      cells[i] = static_cast<std::uint8_t>(Cell::free);
    }
  }
  return out;
}

std::vector<double> clearance_map(const OccupancyGrid& grid) {
  const std::size_t n = grid.num_cells();
  std::vector<std::uint8_t> mark(n);
  for (std::size_t i = 0; i < n; ++i) mark[i] = grid.blocked(grid.unlinear(i));
  std::vector<double> d = squared_distance_transform(mark, grid.size());
  const double res = grid.resolution();
  const CellIndex& size = grid.size();
  for (std::size_t i = 0; i < n; ++i) {
    double dist = std::sqrt(d[i]);
    if (grid.policy().outside_is_occupied) {
      const CellIndex c = grid.unlinear(i);
      for (int k = 0; k < grid.dim(); ++k) dist = std::min(dist, static_cast<double>(std::min(c[k] + 1, size[k] - c[k])));
    }
    d[i] = dist * res;
  }
  return d;
}

ClearanceField::ClearanceField(const OccupancyGrid& grid)
    : geometry_(grid.dim(), grid.origin(), grid.resolution(), CellIndex{1, 1, 1}), size_(grid.size()) {
  outside_blocked_ = grid.policy().outside_is_occupied;
  const std::size_t n = grid.num_cells();
  std::vector<std::uint8_t> mark(n);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    mark[i] = grid.blocked(grid.unlinear(i)) ? 1 : 0;
    any = any || mark[i];
  }
  std::vector<double> g;
  if (any) g = squared_gap(mark, size_);
  const double res = grid.resolution();
  r_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (mark[i]) {
      r_[i] = -1.0f;
      continue;
    }
    double cells = any ? std::sqrt(g[i]) : kInf;
    if (outside_blocked_) {
      const CellIndex c = grid.unlinear(i);
      for (int k = 0; k < grid.dim(); ++k)
        cells = std::min(cells, static_cast<double>(std::min(c[k], size_[k] - 1 - c[k])));
    }
    // Rounded down (float storage, then a relative margin) so R never overstates the gap.
    const double r = std::isfinite(cells) ? cells * res * (1 - 1e-6) : 1e30;
    float f = static_cast<float>(r);
    if (static_cast<double>(f) > r) f = std::nextafter(f, 0.0f);
    r_[i] = f;
  }
}

bool ClearanceField::matches(const OccupancyGrid& grid) const {
  return !r_.empty() && grid.dim() == geometry_.dim() && grid.resolution() == geometry_.resolution() &&
         grid.size() == size_ && grid.origin() == geometry_.origin();
}

double ClearanceField::radius(const VecX& p) const {
  if (r_.empty() || p.size() != geometry_.dim() || !p.allFinite()) return -1;
  const CellIndex c = geometry_.cell_of(p);
  for (int k = 0; k < geometry_.dim(); ++k)
    if (c[k] < 0 || c[k] >= size_[k]) return outside_blocked_ ? -1.0 : 0.0;
  const std::size_t idx = static_cast<std::size_t>(c[0]) + static_cast<std::size_t>(size_[0]) *
                                                                 (static_cast<std::size_t>(c[1]) +
                                                                  static_cast<std::size_t>(size_[1]) * c[2]);
  return r_[idx];
}

}  // namespace canopy
