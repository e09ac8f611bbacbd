#include "plot.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <unistd.h>

#include "canopy/core/error.hpp"

namespace canopy::cli {

std::string python_interpreter() {
  if (const char* p = std::getenv("CANOPY_PYTHON"); p && *p) return p;
  if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}
}  // namespace

void make_figure(const std::string& script, const nlohmann::json& data, const std::filesystem::path& png) {
  const std::string* source = nullptr;
  for (const auto& [name, text] : embedded_plot_scripts())
    if (name == script) source = &text;
  if (!source) throw Error(fmt::format("no plot script named '{}'", script));
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / fmt::format("canopy-plot-{}-{}", ::getpid(), std::random_device{}());
  fs::create_directories(dir);
  const fs::path py = dir / (script + ".py"), js = dir / "data.json", log = dir / "log.txt";
  std::ofstream(py) << *source;
  std::ofstream(js) << data.dump();
  if (png.has_parent_path()) fs::create_directories(png.parent_path());
  const std::string cmd = fmt::format("MPLBACKEND=Agg {} {} {} {} > {} 2>&1", shell_quote(python_interpreter()),
                                      shell_quote(py.string()), shell_quote(js.string()),
                                      shell_quote(fs::absolute(png).string()), shell_quote(log.string()));
  const int rc = std::system(cmd.c_str());
  std::string output;
  {
    std::ifstream in(log);
    output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (rc != 0 || !fs::exists(png))
    throw Error(fmt::format("figure {}: python ({}) failed (run scripts/setup.sh for matplotlib): {}", png.string(),
                            python_interpreter(), output));
}


nlohmann::json grid_image(const OccupancyGrid& g, int max_cells, int u, int v) {
  const CellIndex& n = g.size();
  const int step = std::max(1, (std::max(n[u], n[v]) + max_cells - 1) / max_cells);
  const int mu = (n[u] + step - 1) / step, mv = (n[v] + step - 1) / step;
  std::vector<int> img(static_cast<std::size_t>(mu) * mv, 0);
  const auto rank = [](Cell c) { return c == Cell::occupied ? 2 : c == Cell::unknown ? 1 : 0; };
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const CellIndex c{i, j, k};
        int& x = img[static_cast<std::size_t>(c[v] / step) * mu + c[u] / step];
        x = std::max(x, rank(g.at(c)));
      }
  nlohmann::json rows = nlohmann::json::array();
  for (int j = 0; j < mv; ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (int i = 0; i < mu; ++i) row.push_back(img[static_cast<std::size_t>(j) * mu + i]);
    rows.push_back(std::move(row));
  }
  return nlohmann::json{{"cells", rows}, {"step", step}};
}

}  // namespace canopy::cli
