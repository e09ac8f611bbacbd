#pragma once
/// @file Lattice families built once and cached: `canopy fly` and the simulation tests need
/// a family that may not be shipped as a file; building it takes from seconds to minutes, so
/// it is built from its YAML config on first use and stored in a cache directory under a name
/// that includes a hash of the config text and of the software version (any edit rebuilds).
#include <string>

#include "canopy/lattice/lattice.hpp"

namespace canopy {

/// The cache directory: $CANOPY_CACHE_DIR, else $XDG_CACHE_HOME/canopy, else ~/.cache/canopy,
/// else <tmp>/canopy-cache.
std::string default_lattice_cache_dir();

/// Path of the cached lattice of a config file in `cache_dir`.
std::string cached_lattice_path(const std::string& config_path, const std::string& cache_dir);

/// Reads the cached lattice of `config_path` from `cache_dir`, or builds it (written to a
/// temporary file and renamed, so concurrent users never see a partial file). `built` is set
/// to true when it had to be built. FormatError for a bad config.
Lattice load_or_build_lattice(const std::string& config_path, const std::string& cache_dir, bool* built = nullptr);

}  // namespace canopy
