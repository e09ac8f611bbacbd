#pragma once
// The lattice provider of every command: builds and loads through the library, and prints what
// it builds (the library never prints).
#include "canopy/experiments/lattice_provider.hpp"

namespace canopy::cli {

/// A provider that reports builds on stderr unless `quiet`.
LatticeProvider cli_lattice_provider(bool quiet);

}  // namespace canopy::cli
