// The shipped test lattice (data/lattices/test2d.yaml), built in full: thread independence
// down to the file bytes, stored edges re-solving to their costs, fresh-sample ratio.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/io.hpp"

namespace canopy {
namespace {

TEST(Test2dLattice, SameBytesOnOneAndTwoThreadsAndEdgesReSolve) {
  const auto cfg = read_build_config(CANOPY_SOURCE_DIR "/data/lattices/test2d.yaml");
  std::string bytes[2];
  BuildResult res[2];
  for (int t = 0; t < 2; ++t) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t + 1));
    res[t] = build_lattice_with_report(cfg);
    bytes[t] = serialize_lattice(res[t].lattice);
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  const Lattice& lat = res[0].lattice;
  EXPECT_EQ(lat.vertices.size(), cfg.max_vertices);
  for (std::size_t k = 1; k < lat.dispersion_list.size(); ++k) EXPECT_LE(lat.dispersion_list[k], lat.dispersion_list[k - 1]);
  const BvpSolver solver(lat.params.dynamics, lat.params.bvp_options());
  for (const auto& e : lat.edges) {
    VecX shift(2);
    for (int a = 0; a < 2; ++a) shift[a] = 2 * lat.params.pmax * e.tile[static_cast<std::size_t>(a)];
    const auto r = solver.solve(lat.vertices[e.from], lat.vertices[e.to].translated(shift));
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r.cost, e.cost, 1e-9 * e.cost);
  }
  for (const auto& m : res[0].report.members) {
    EXPECT_EQ(m.without_out_edges, 0u) << m.vertices;
    EXPECT_EQ(m.without_in_edges, 0u) << m.vertices;
  }
  // Fresh samples, as many as the builder's: stated bound 1.7 for this small lattice.
  const auto est = estimate_dispersion(lat, lat.vertices.size(), lat.params.samples, 2024);
  EXPECT_LT(est.ratio, 1.7);
  EXPECT_GT(est.ratio, 0.9);
  // The file round trip keeps the family usable.
  const Lattice back = parse_lattice(bytes[0], "test2d");
  EXPECT_EQ(back.graph(back.default_member())->num_edges(), lat.num_edges(lat.default_member()));
}

}  // namespace
}  // namespace canopy
