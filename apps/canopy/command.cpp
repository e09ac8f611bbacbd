#include "command.hpp"

namespace canopy::cli {

std::vector<std::pair<std::string, Registrar>>& registry() {
  static std::vector<std::pair<std::string, Registrar>> r;
  return r;
}

Registration::Registration(std::string key, Registrar r) { registry().emplace_back(std::move(key), std::move(r)); }

int& exit_code() {
  static int code = kExitOk;
  return code;
}

}  // namespace canopy::cli
