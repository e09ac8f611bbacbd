#include <gtest/gtest.h>

#include <cmath>

#include "canopy/lattice/builder.hpp"
#include "lattice/lattice_test_util.hpp"

namespace canopy {
namespace {

using test::tiny_build;

TEST(Family, GraphOfKVerticesHasThePrefixAndItsEdges) {
  const Lattice& lat = tiny_build().lattice;
  for (std::size_t k = 1; k <= lat.vertices.size(); ++k) {
    SCOPED_TRACE(k);
    const auto g = lat.graph(k);
    ASSERT_EQ(g->num_vertices(), k);
    EXPECT_EQ(g->dispersion(), lat.dispersion(k));
    EXPECT_EQ(g->num_edges(), lat.num_edges(k));
    for (std::uint32_t i = 0; i < k; ++i) EXPECT_EQ(g->vertex(i), lat.vertices[i]);
    std::size_t expected = 0;
    for (const auto& e : lat.edges)
      if (e.from < k && e.to < k && e.cost <= lat.params.edge_factor * lat.dispersion(k)) ++expected;
    EXPECT_EQ(g->num_edges(), expected);
    for (std::uint32_t i = 0; i < k; ++i) {
      const auto out = g->out_edges(i);
      for (std::size_t n = 0; n < out.size(); ++n) {
        EXPECT_LT(out[n].to, k);
        EXPECT_LE(out[n].cost, 2 * g->dispersion());
        const auto& seg = g->segment(g->edge_index(i, n));
        const State end = g->vertex(out[n].to).translated(g->tile_origin({out[n].tile[0], out[n].tile[1], out[n].tile[2]}));
        EXPECT_LT(seg.state_at(0, 3).max_abs_diff(g->vertex(i)), 1e-9);
        EXPECT_LT(seg.state_at(seg.duration(), 3).max_abs_diff(end), 1e-6);
      }
    }
  }
  // Nested: a larger member never loses an edge among the smaller member's vertices unless its
  // tighter threshold drops it; and the mean degree is edges / vertices.
  const auto g16 = lat.graph(16);
  EXPECT_DOUBLE_EQ(g16->mean_out_degree(), static_cast<double>(g16->num_edges()) / 16.0);
}

TEST(Family, GraphByDispersionTakesTheFewestVertices) {
  const Lattice& lat = tiny_build().lattice;
  for (std::size_t k = 1; k <= lat.vertices.size(); ++k) {
    const double target = lat.dispersion(k);
    const auto n = lat.vertices_for_dispersion(target);
    ASSERT_TRUE(n.has_value());
    EXPECT_LE(*n, k);
    EXPECT_LE(lat.dispersion(*n), target);
    if (*n > 1) {
      EXPECT_GT(lat.dispersion(*n - 1), target);
    }
    EXPECT_EQ(lat.graph_for_dispersion(target)->num_vertices(), *n);
  }
  EXPECT_EQ(lat.vertices_for_dispersion(1e12), std::optional<std::size_t>(1));
  EXPECT_FALSE(lat.vertices_for_dispersion(0.5 * lat.dispersion_list.back()).has_value());
  EXPECT_THROW(lat.graph_for_dispersion(0.5 * lat.dispersion_list.back()), InvalidArgument);
}

TEST(Family, OutOfRangeInfiniteAndUnsearchableAreRejected) {
  Lattice lat = tiny_build().lattice;
  EXPECT_THROW(lat.graph(0), InvalidArgument);
  EXPECT_THROW(lat.graph(17), InvalidArgument);
  Lattice inf = lat;
  inf.dispersion_list[0] = kInf;
  inf.dispersion_list[1] = kInf;
  EXPECT_THROW(inf.graph(2), InvalidArgument);
  EXPECT_NO_THROW(inf.graph(3));
  EXPECT_EQ(inf.vertices_for_dispersion(1e12), std::optional<std::size_t>(3));
  EXPECT_EQ(inf.num_edges(2), 0u);
  Lattice cost_only = lat;
  cost_only.unsearchable_reason = "cost-only edges";
  EXPECT_THROW(cost_only.graph(4), InvalidArgument);
}

TEST(Family, DefaultMemberIsTheMiddleOne) {
  Lattice lat = tiny_build().lattice;
  EXPECT_EQ(lat.default_member(), 8u);  // family {4, 8, 16}
  lat.family = {4, 8, 12, 16};
  EXPECT_EQ(lat.default_member(), 12u);
  lat.family.clear();
  EXPECT_EQ(lat.default_member(), 16u);
}

TEST(Family, PolynomialsReSolvedWhenNotStored) {
  const Lattice& with = tiny_build().lattice;
  Lattice without = with;
  without.segments.clear();
  const auto a = with.graph(16), b = without.graph(16);
  ASSERT_EQ(a->num_edges(), b->num_edges());
  for (std::size_t e = 0; e < a->num_edges(); ++e) {
    const auto& sa = a->segment(e);
    const auto& sb = b->segment(e);
    ASSERT_EQ(sa.num_coeffs(), sb.num_coeffs());
    EXPECT_NEAR(sa.duration(), sb.duration(), 1e-12);
    for (int ax = 0; ax < sa.dim(); ++ax)
      for (int c = 0; c < sa.num_coeffs(); ++c) EXPECT_NEAR(sa.coeff(ax, c), sb.coeff(ax, c), 1e-9);
  }
  Lattice broken = with;
  broken.segments.pop_back();
  EXPECT_THROW(broken.graph(16), InvalidArgument);
}

}  // namespace
}  // namespace canopy
