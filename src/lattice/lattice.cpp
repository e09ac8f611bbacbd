#include "canopy/lattice/lattice.hpp"

#include <cmath>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace canopy {

namespace {

VecX tile_translation(const LatticeParams& p, const TileOffset& t) {
  VecX o = VecX::Zero(p.dynamics.dim);
  if (!p.tiled) return o;
  for (int i = 0; i < p.dynamics.dim; ++i) o[i] = 2.0 * p.pmax * t[static_cast<std::size_t>(i)];
  return o;
}

bool in_member(const StoredEdge& e, std::size_t k, double threshold) {
  return e.from < k && e.to < k && e.cost <= threshold;
}

}  // namespace

std::uint16_t Lattice::reduction_bit(std::size_t k) const {
  if (redundant.size() != edges.size()) return 0;
  for (std::size_t f = 0; f < family.size() && f < 16; ++f)
    if (family[f] == k) return static_cast<std::uint16_t>(1u << f);
  return 0;
}

LatticeGraphPtr Lattice::graph(std::size_t k, bool full) const {
  if (!unsearchable_reason.empty())
    throw InvalidArgument(fmt::format("this lattice cannot be searched: {}", unsearchable_reason));
  if (k < 1 || k > vertices.size())
    throw InvalidArgument(fmt::format("lattice member with {} vertices requested; the lattice has 1..{}", k,
                                      vertices.size()));
  if (dispersion_list.size() < k)
    throw InvalidArgument(fmt::format("lattice has no dispersion recorded for {} vertices", k));
  const double disp = dispersion(k);
  if (!std::isfinite(disp))
    throw InvalidArgument(fmt::format("the first {} lattice vertices have infinite dispersion (some sample unreachable)", k));
  if (!segments.empty() && segments.size() != edges.size())
    throw InvalidArgument(fmt::format("lattice has {} polynomials for {} edges", segments.size(), edges.size()));
  const double threshold = params.edge_factor * disp;
  const std::uint16_t bit = full ? 0 : reduction_bit(k);
  std::vector<std::size_t> ids;
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (in_member(edges[e], k, threshold) && !(bit && (redundant[e] & bit))) ids.push_back(e);
  std::vector<EdgeSpec> specs(ids.size());
  if (!segments.empty()) {
    for (std::size_t n = 0; n < ids.size(); ++n) {
      const auto& e = edges[ids[n]];
      specs[n] = EdgeSpec{e.from, LatticeEdge{e.to, e.tile, e.cost, e.duration}, segments[ids[n]]};
    }
  } else {
    const BvpSolver solver(params.dynamics, params.bvp_options());
    std::vector<std::uint8_t> failed(ids.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ids.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t n = r.begin(); n != r.end(); ++n) {
        const auto& e = edges[ids[n]];
        PolySegment seg;
        const auto res = solver.solve(vertices[e.from], vertices[e.to].translated(tile_translation(params, e.tile)), seg);
        if (!res.ok()) failed[n] = 1;
        specs[n] = EdgeSpec{e.from, LatticeEdge{e.to, e.tile, e.cost, e.duration}, seg};
      }
    });
    for (std::size_t n = 0; n < ids.size(); ++n)
      if (failed[n]) {
        const auto& e = edges[ids[n]];
        throw InvalidArgument(fmt::format("lattice edge {} -> {} (tile {}, {}, {}) does not re-solve to a feasible primitive",
                                          e.from, e.to, e.tile[0], e.tile[1], e.tile[2]));
      }
  }
  std::vector<State> vs(vertices.begin(), vertices.begin() + static_cast<std::ptrdiff_t>(k));
  return std::make_shared<const LatticeGraph>(params, std::move(vs), std::move(specs), disp);
}

std::optional<std::size_t> Lattice::vertices_for_dispersion(double target) const {
  const std::size_t n = std::min(vertices.size(), dispersion_list.size());
  for (std::size_t k = 1; k <= n; ++k)
    if (std::isfinite(dispersion_list[k - 1]) && dispersion_list[k - 1] <= target) return k;
  return std::nullopt;
}

LatticeGraphPtr Lattice::graph_for_dispersion(double target) const {
  const auto k = vertices_for_dispersion(target);
  if (!k) {
    const double best = dispersion_list.empty() ? kInf : dispersion_list.back();
    throw InvalidArgument(fmt::format("no lattice member has dispersion <= {} (the lowest is {})", target, best));
  }
  return graph(*k);
}

std::size_t Lattice::default_member() const {
  if (default_vertices != 0) return default_vertices;
  if (family.empty()) return vertices.size();
  return family[family.size() / 2];
}

std::size_t Lattice::num_edges(std::size_t k, bool full) const {
  if (k < 1 || k > vertices.size() || k > dispersion_list.size() || !std::isfinite(dispersion(k))) return 0;
  const double threshold = params.edge_factor * dispersion(k);
  const std::uint16_t bit = full ? 0 : reduction_bit(k);
  std::size_t n = 0;
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (in_member(edges[e], k, threshold) && !(bit && (redundant[e] & bit))) ++n;
  return n;
}

}  // namespace canopy
