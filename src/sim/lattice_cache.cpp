#include "canopy/sim/lattice_cache.hpp"

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "canopy/core/error.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"

namespace canopy {

namespace fs = std::filesystem;

std::string default_lattice_cache_dir() {
  if (const char* d = std::getenv("CANOPY_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "canopy").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "canopy").string();
  return (fs::temp_directory_path() / "canopy-cache").string();
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "", "cannot open the lattice config");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

std::string cached_lattice_path(const std::string& config_path, const std::string& cache_dir) {
#ifdef CANOPY_VERSION
  const std::string version = CANOPY_VERSION;
#else
  const std::string version = "0";
#endif
  const std::string text = read_text(config_path) + "\n#format-of:" + version;
  return (fs::path(cache_dir) / fmt::format("{}-{:016x}.lattice", fs::path(config_path).stem().string(), fnv1a(text)))
      .string();
}

Lattice load_or_build_lattice(const std::string& config_path, const std::string& cache_dir, bool* built) {
  const std::string path = cached_lattice_path(config_path, cache_dir);
  if (built) *built = false;
  if (fs::exists(path)) {
    try {
      return read_lattice(path);
    } catch (const Error&) {
      // A corrupt cache entry is rebuilt below.
    }
  }
  const BuildConfig cfg = read_build_config(config_path);
  Lattice lat = build_lattice(cfg);
  if (built) *built = true;
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  const std::string tmp = fmt::format("{}.tmp-{}-{}", path, ::getpid(), std::random_device{}());
  try {
    write_lattice(lat, tmp);
    fs::rename(tmp, path, ec);
    if (ec) fs::remove(tmp, ec);
  } catch (const Error&) {
    fs::remove(tmp, ec);  // an unwritable cache only costs a rebuild next time
  }
  return lat;
}

}  // namespace canopy
