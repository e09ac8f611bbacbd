// Control-set reduction: every dropped edge keeps a kept two-edge replacement within
// (1 + delta); shortest paths of a reduced member cost at least those of the full member and at
// most (1 + delta) times them (exhaustive Dijkstra over (vertex, tile) states); the masks
// survive the lattice file.
#include "canopy/lattice/reduction.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <queue>
#include <tuple>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"
#include "lattice/lattice_test_util.hpp"

namespace canopy {
namespace {

using Node = std::tuple<std::uint32_t, int, int>;  // vertex, tile x, tile y

/// Exhaustive Dijkstra from vertex 0 in tile (0, 0) over tiles within +-R.
std::map<Node, double> all_costs(const LatticeGraph& g, int R) {
  std::map<Node, double> dist;
  using Item = std::pair<double, Node>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[{0, 0, 0}] = 0;
  q.push({0.0, {0, 0, 0}});
  while (!q.empty()) {
    const auto [d, n] = q.top();
    q.pop();
    if (d > dist[n]) continue;
    const auto [v, tx, ty] = n;
    for (const auto& e : g.out_edges(v)) {
      const Node m{e.to, tx + e.tile[0], ty + e.tile[1]};
      if (std::abs(std::get<1>(m)) > R || std::abs(std::get<2>(m)) > R) continue;
      const double d2 = d + e.cost;
      auto it = dist.find(m);
      if (it == dist.end() || d2 < it->second) {
        dist[m] = d2;
        q.push({d2, m});
      }
    }
  }
  return dist;
}

BuildConfig config(double delta) {
  BuildConfig cfg = test::tiny_config();
  cfg.max_vertices = 16;
  cfg.family = {8, 16};
  cfg.control_set_delta = delta;
  return cfg;
}

TEST(ControlSetReduction, EveryDroppedEdgeHasAKeptTwoEdgeReplacement) {
  for (const double delta : {0.0, 0.2, 0.6}) {
    SCOPED_TRACE(delta);
    const BuildResult r = build_lattice_with_report(config(delta));
    const Lattice& L = r.lattice;
    ASSERT_EQ(L.redundant.size(), L.edges.size());
    ASSERT_EQ(r.report.reductions.size(), 2u);
    for (std::size_t f = 0; f < L.family.size(); ++f) {
      const std::size_t k = L.family[f];
      const auto bit = static_cast<std::uint16_t>(1u << f);
      const double thr = L.params.edge_factor * L.dispersion(k);
      std::map<std::tuple<std::uint32_t, std::uint32_t, TileOffset>, double> kept;
      std::size_t in_member = 0, dropped = 0;
      for (std::size_t e = 0; e < L.edges.size(); ++e) {
        const auto& E = L.edges[e];
        if (E.from >= k || E.to >= k || E.cost > thr) {
          EXPECT_EQ(L.redundant[e] & bit, 0) << "an edge outside member " << k << " is marked";
          continue;
        }
        ++in_member;
        if (L.redundant[e] & bit) ++dropped;
        else kept[{E.from, E.to, E.tile}] = E.cost;
      }
      EXPECT_EQ(r.report.reductions[f].edges_before, in_member);
      EXPECT_EQ(r.report.reductions[f].edges_after, in_member - dropped);
      EXPECT_EQ(L.graph(k)->num_edges(), in_member - dropped);
      EXPECT_EQ(L.graph(k, true)->num_edges(), in_member);
      if (delta >= 0.6) {
        EXPECT_GT(dropped, 0u);
      }
      for (std::size_t e = 0; e < L.edges.size(); ++e) {
        const auto& E = L.edges[e];
        if (!(L.redundant[e] & bit)) continue;
        bool found = false;
        for (const auto& [key, c1] : kept) {
          const auto& [a, m, t1] = key;
          if (a != E.from) continue;
          const TileOffset t2{static_cast<std::int8_t>(E.tile[0] - t1[0]), static_cast<std::int8_t>(E.tile[1] - t1[1]),
                              static_cast<std::int8_t>(E.tile[2] - t1[2])};
          const auto it = kept.find({m, E.to, t2});
          if (it != kept.end() && c1 <= E.cost && it->second <= E.cost && c1 + it->second <= (1 + delta) * E.cost) {
            found = true;
            break;
          }
        }
        EXPECT_TRUE(found) << "edge " << e << " dropped without a kept replacement";
      }
    }
  }
}

TEST(ControlSetReduction, ShortestPathsStayWithinOnePlusDelta) {
  const double delta = 0.3;
  const Lattice L = build_lattice(config(delta));
  for (const std::size_t k : L.family) {
    const auto full = all_costs(*L.graph(k, true), 2), reduced = all_costs(*L.graph(k), 2);
    std::size_t compared = 0;
    for (const auto& [node, c] : full) {
      const auto it = reduced.find(node);
      // With tiles bounded to +-2 a replacement may need a tile outside the bound; skip those.
      if (it == reduced.end()) continue;
      ++compared;
      EXPECT_GE(it->second, c * (1 - 1e-12));
      EXPECT_LE(it->second, c * (1 + delta) + 1e-9);
    }
    EXPECT_GT(compared, full.size() / 2);
  }
}

TEST(ControlSetReduction, MasksSurviveTheLatticeFileAndConfigKey) {
  const Lattice L = build_lattice(config(0.5));
  const auto path = (std::filesystem::temp_directory_path() / "canopy_reduced_test.lattice").string();
  write_lattice(L, path);
  const Lattice back = read_lattice(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.redundant, L.redundant);
  EXPECT_DOUBLE_EQ(back.reduction_delta, 0.5);
  EXPECT_EQ(back.graph(16)->num_edges(), L.graph(16)->num_edges());
  const std::string base =
      "dim: 2\norder: 3\nvmax: 3\namax: 3\nrho: 10\npmax: 2\ntiled: true\ndispersion: both_ways\n"
      "samples: 100\nseed: 1\nmax_vertices: 10\nfamily: [5, 10]\n";
  EXPECT_DOUBLE_EQ(parse_build_config(base + "control_set_delta: 0.25\n", "ok.yaml").control_set_delta, 0.25);
  EXPECT_LT(parse_build_config(base, "ok.yaml").control_set_delta, 0);
  EXPECT_THROW(parse_build_config(base + "control_set_delta: -1\n", "bad.yaml"), FormatError);
  EXPECT_THROW(parse_build_config(base + "control_set_delta: .nan\n", "bad.yaml"), FormatError);
  EXPECT_EQ(parse_build_config(base + "default_member: 10\n", "ok.yaml").default_member, 10u);
  EXPECT_EQ(parse_build_config(base, "ok.yaml").default_member, 0u);
  EXPECT_THROW(parse_build_config(base + "default_member: 7\n", "bad.yaml"), FormatError);  // not in family
  EXPECT_THROW(parse_build_config(base + "default_member: -5\n", "bad.yaml"), FormatError);
  Lattice bad = L;
  EXPECT_THROW(reduce_control_sets(bad, -0.1), InvalidArgument);
}

}  // namespace
}  // namespace canopy
