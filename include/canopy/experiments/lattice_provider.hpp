#pragma once
/// @file The one way to get a lattice from a path (docs/architecture.md, "Experiments layer"):
/// a lattice file is read; a build config (.yaml / .yml) is built once and cached in a cache
/// directory under a name that includes a hash of the config text and of the software version
/// (any edit rebuilds); either is loaded once per provider and shared by every planner made
/// from it.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/lattice.hpp"

namespace canopy {

/// The cache directory: $CANOPY_CACHE_DIR, else $XDG_CACHE_HOME/canopy, else ~/.cache/canopy,
/// else <tmp>/canopy-cache.
std::string default_lattice_cache_dir();

/// Path of the cached lattice of a config file in `cache_dir`.
std::string cached_lattice_path(const std::string& config_path, const std::string& cache_dir);

/// Reads the cached lattice of `config_path` from `cache_dir`, or builds it (written to a
/// temporary file and renamed, so concurrent users never see a partial file). `built` is set
/// to true when it had to be built; `progress` sees the build. FormatError for a bad config.
Lattice load_or_build_lattice(const std::string& config_path, const std::string& cache_dir, bool* built = nullptr,
                              const BuildProgress& progress = {});

/// Something a provider did, for a front end to show (the library never prints).
struct LatticeNotice {
  enum class Kind : std::uint8_t { building, built, loaded } kind = Kind::loaded;
  std::string path;         ///< the config or lattice file
  std::string cache_path;   ///< where a built lattice is cached ("" for files)
  double seconds = 0;       ///< for built
  std::size_t vertices = 0, edges = 0;
};

class LatticeProvider {
 public:
  /// `cache_dir` empty: default_lattice_cache_dir(). `notice` (optional) hears every build
  /// and load; `progress` (optional) every step of a build.
  explicit LatticeProvider(std::string cache_dir = "", std::function<void(const LatticeNotice&)> notice = {},
                           BuildProgress progress = {});

  /// The lattice at `path` (a lattice file, or a build config built once and cached), loaded
  /// once and shared. Throws FormatError naming the file when it does not exist, cannot be
  /// read or built, or cannot be searched (a cost-only import). Thread-safe.
  std::shared_ptr<const Lattice> get(const std::string& path);
  const std::string& cache_dir() const { return cache_dir_; }

 private:
  std::string cache_dir_;
  std::function<void(const LatticeNotice&)> notice_;
  BuildProgress progress_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<const Lattice>> loaded_;
};

}  // namespace canopy
