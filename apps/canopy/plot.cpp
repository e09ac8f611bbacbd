#include "plot.hpp"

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

}  // namespace canopy::cli
