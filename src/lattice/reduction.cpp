#include "canopy/lattice/reduction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <tbb/parallel_for.h>
#include <unordered_map>

namespace canopy {

namespace {

/// Tile offset (each component in {-1, 0, 1}) as 0..26, or -1 when out of range.
int tile_code(int x, int y, int z) {
  if (x < -1 || x > 1 || y < -1 || y > 1 || z < -1 || z > 1) return -1;
  return (x + 1) + 3 * (y + 1) + 9 * (z + 1);
}

std::uint64_t edge_key(std::uint32_t from, std::uint32_t to, int tile) {
  return (static_cast<std::uint64_t>(from) << 37) | (static_cast<std::uint64_t>(to) << 5) | static_cast<std::uint64_t>(tile);
}

struct Kept {
  std::uint32_t to;
  TileOffset tile;
  double cost;
};

ReductionReport reduce_member(const Lattice& L, std::size_t k, double threshold, double delta, std::uint16_t bit,
                              std::vector<std::uint16_t>& redundant) {
  const auto t0 = std::chrono::steady_clock::now();
  ReductionReport rep;
  rep.vertices = k;
  std::vector<std::size_t> ids;
  for (std::size_t e = 0; e < L.edges.size(); ++e) {
    const auto& E = L.edges[e];
    if (E.from < k && E.to < k && E.cost <= threshold) ids.push_back(e);
  }
  std::stable_sort(ids.begin(), ids.end(), [&](std::size_t a, std::size_t b) { return L.edges[a].cost < L.edges[b].cost; });
  rep.edges_before = ids.size();
  std::vector<std::vector<Kept>> kept(k);  // per start vertex, in increasing cost (appended in order)
  std::unordered_map<std::uint64_t, double> kept_cost;
  kept_cost.reserve(ids.size());
  double ratio_sum = 0;
  std::size_t dropped = 0;
  for (const std::size_t e : ids) {
    const StoredEdge& E = L.edges[e];
    const double limit = (1 + delta) * E.cost;
    double best = kInf;
    for (const Kept& h : kept[E.from]) {
      if (h.cost >= limit) break;
      const int t2 = tile_code(E.tile[0] - h.tile[0], E.tile[1] - h.tile[1], E.tile[2] - h.tile[2]);
      if (t2 < 0) continue;
      const auto it = kept_cost.find(edge_key(h.to, E.to, t2));
      if (it == kept_cost.end()) continue;
      const double c = h.cost + it->second;
      if (c <= limit && c < best) {
        best = c;
        break;  // one replacement is enough
      }
    }
    if (best <= limit) {
      redundant[e] |= bit;
      ++dropped;
      const double r = E.cost > 0 ? best / E.cost : 1.0;
      ratio_sum += r;
      rep.max_cost_ratio = std::max(rep.max_cost_ratio, r);
      continue;
    }
    kept[E.from].push_back(Kept{E.to, E.tile, E.cost});
    kept_cost.emplace(edge_key(E.from, E.to, tile_code(E.tile[0], E.tile[1], E.tile[2])), E.cost);
  }
  rep.edges_after = rep.edges_before - dropped;
  rep.mean_cost_ratio = dropped > 0 ? ratio_sum / static_cast<double>(dropped) : 1.0;
  rep.mean_degree_before = static_cast<double>(rep.edges_before) / static_cast<double>(k);
  rep.mean_degree_after = static_cast<double>(rep.edges_after) / static_cast<double>(k);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace

std::vector<ReductionReport> reduce_control_sets(Lattice& L, double delta) {
  if (!(delta >= 0) || !std::isfinite(delta))
    throw InvalidArgument(fmt::format("control-set reduction: delta must be finite and >= 0, got {}", delta));
  if (L.family.size() > 16) throw InvalidArgument("control-set reduction: at most 16 family members");
  L.redundant.assign(L.edges.size(), 0);
  L.reduction_delta = delta;
  std::vector<ReductionReport> reports(L.family.size());
  // Members are independent (each writes its own bit): one task each.
  std::vector<std::vector<std::uint16_t>> masks(L.family.size(), std::vector<std::uint16_t>(L.edges.size(), 0));
  tbb::parallel_for(std::size_t{0}, L.family.size(), [&](std::size_t f) {
    const std::size_t k = L.family[f];
    const double d = L.dispersion(k);
    if (!std::isfinite(d)) return;
    reports[f] = reduce_member(L, k, L.params.edge_factor * d, delta, static_cast<std::uint16_t>(1u << f), masks[f]);
  });
  for (const auto& m : masks)
    for (std::size_t e = 0; e < m.size(); ++e) L.redundant[e] |= m[e];
  return reports;
}

}  // namespace canopy
