// Example 1: build a minimum-dispersion lattice family from a build config and save it.
//
//   01_build_lattice [CONFIG.yaml] [OUT.lattice]
//
// CONFIG defaults to data/lattices/test2d.yaml (a small 2D family that builds in about a
// second), OUT to test2d.lattice. One build yields the whole nested family: the member with k
// vertices is the first k of them, with the dispersion recorded after vertex k.
#include <cstdio>
#include <exception>
#include <string>

#include "canopy/experiments/data.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"

int main(int argc, char** argv) {
  try {
    const std::string config_path = argc > 1 ? argv[1] : canopy::data_file("lattices/test2d.yaml").string();
    const std::string out = argc > 2 ? argv[2] : "test2d.lattice";

    const canopy::BuildConfig config = canopy::read_build_config(config_path);  // FormatError on a bad field
    const canopy::BuildResult built = canopy::build_lattice_with_report(config);
    const canopy::Lattice& lattice = built.lattice;

    std::printf("%s: %zu vertices, %zu edges in %.2f s\n", config_path.c_str(), lattice.vertices.size(),
                lattice.edges.size(), built.report.total_s);
    for (const std::uint32_t k : lattice.family)
      std::printf("  member %4u vertices: dispersion %8.3f, %6zu edges\n", k, lattice.dispersion(k),
                  lattice.num_edges(k));
    canopy::write_lattice(lattice, out);
    std::printf("wrote %s\n", out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "01_build_lattice: %s\n", e.what());
    return 2;
  }
}
