#include "canopy/experiments/data.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <vector>

#include "canopy/core/error.hpp"

#ifndef CANOPY_INSTALL_DATADIR
#define CANOPY_INSTALL_DATADIR "share"
#endif

namespace canopy {

namespace fs = std::filesystem;

namespace {
const char* const kMarker = "missions/default.yaml";
bool holds_data(const fs::path& d) {
  std::error_code ec;
  return fs::exists(d / kMarker, ec);
}
}  // namespace

fs::path data_directory() {
  if (const char* d = std::getenv("CANOPY_DATA_DIR"); d && *d) {
    if (!holds_data(d)) throw Error(fmt::format("CANOPY_DATA_DIR={}: no {} there", d, kMarker));
    return d;
  }
  std::vector<fs::path> looked;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / CANOPY_INSTALL_DATADIR / "canopy" / "data";
    if (holds_data(installed)) return installed;
    looked.push_back(installed);
  }
  std::vector<fs::path> roots;
  if (!ec) roots.push_back(exe.parent_path());
  roots.push_back(fs::current_path(ec));
  for (fs::path p : roots) {
    for (int up = 0; up < 8 && !p.empty(); ++up) {
      if (holds_data(p / "data")) return p / "data";
      looked.push_back(p / "data");
      if (p == p.parent_path()) break;
      p = p.parent_path();
    }
  }
  std::string where;
  for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l.string();
  throw Error(fmt::format("cannot find canopy's data directory (a folder with {}); looked in {}; set CANOPY_DATA_DIR",
                          kMarker, where));
}

fs::path data_file(const std::string& relative) {
  const fs::path p = data_directory() / relative;
  std::error_code ec;
  if (!fs::exists(p, ec)) throw Error(fmt::format("{}: not in canopy's data directory", p.string()));
  return p;
}

}  // namespace canopy
