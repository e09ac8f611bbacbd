// Writes the seed corpus of the lattice_file and lattice_read fuzz targets: small lattices
// built by canopy itself (2D q = 3 with polynomials, 2D q = 2 without, 3D q = 2 untiled).
//   canopy_make_lattice_seeds OUT_DIR
#include <cstdio>
#include <string>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/io.hpp"

namespace {

canopy::BuildConfig config(int dim, int order, bool tiled, std::uint32_t vertices, std::uint64_t samples) {
  canopy::BuildConfig c;
  auto& p = c.params;
  p.dynamics.dim = dim;
  p.dynamics.order = order;
  p.dynamics.limits.vmax = 2;
  p.dynamics.limits.amax = 2;
  p.rho = 10;
  p.pmax = 1;
  p.tiled = tiled;
  p.samples = samples;
  p.seed = 3;
  c.max_vertices = vertices;
  c.family = {vertices / 2, vertices};
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  auto q3 = config(2, 3, true, 4, 40);
  canopy::write_lattice(canopy::build_lattice(q3), out + "/d2q3_tiled_polys.lattice");
  auto q2 = config(2, 2, true, 6, 80);
  canopy::write_lattice(canopy::build_lattice(q2), out + "/d2q2_tiled.lattice", canopy::LatticeWriteOptions{false});
  auto d3 = config(3, 2, false, 4, 60);
  canopy::write_lattice(canopy::build_lattice(d3), out + "/d3q2_untiled_polys.lattice");
  return 0;
}
