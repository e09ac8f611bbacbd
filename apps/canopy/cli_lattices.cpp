#include "cli_lattices.hpp"

#include <cstdio>

namespace canopy::cli {

LatticeProvider cli_lattice_provider(bool quiet) {
  return LatticeProvider("", [quiet](const LatticeNotice& n) {
    if (quiet) return;
    if (n.kind == LatticeNotice::Kind::building)
      std::fprintf(stderr, "canopy: building lattice %s once (cached in %s)...\n", n.path.c_str(), n.cache_path.c_str());
    else if (n.kind == LatticeNotice::Kind::built)
      std::fprintf(stderr, "canopy: built %s: %zu vertices, %zu edges in %.1f s\n", n.path.c_str(), n.vertices, n.edges,
                   n.seconds);
  });
}

}  // namespace canopy::cli
