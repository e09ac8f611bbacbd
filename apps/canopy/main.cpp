// The `canopy` command line: adaptive minimum-dispersion motion planning for quadrotors.
#include <algorithm>
#include <cstdio>
#include <yaml-cpp/exceptions.h>

#include "canopy/core/error.hpp"
#include "command.hpp"

int main(int argc, char** argv) {
  using namespace canopy::cli;
  CLI::App app{"canopy: fast, adaptive, search-based motion planning for quadrotors in clutter", "canopy"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("canopy ") + CANOPY_VERSION);
  auto& reg = registry();
  std::stable_sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [key, add] : reg) add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  } catch (const Exit& e) {
    if (!e.message.empty()) std::fprintf(stderr, "canopy: %s\n", e.message.c_str());
    return e.code;
  } catch (const canopy::Error& e) {
    std::fprintf(stderr, "canopy: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const YAML::Exception& e) {
    std::fprintf(stderr, "canopy: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "canopy: internal error: %s\n", e.what());
    return 3;
  }
  return exit_code();
}
