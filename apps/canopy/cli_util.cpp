#include "cli_util.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>

#include "canopy/experiments/runs.hpp"

namespace canopy::cli {

std::vector<double> parse_numbers(const std::string& text, const std::string& what) {
  std::vector<double> out;
  size_t pos = 0;
  while (true) {
    const size_t comma = text.find(',', pos);
    std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    item = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    if (item.empty()) throw InvalidArgument(fmt::format("{}: empty number in '{}'", what, text));
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &end);
    if (end != item.c_str() + item.size() || errno == ERANGE)
      throw InvalidArgument(fmt::format("{}: '{}' is not a number", what, item));
    if (!std::isfinite(v)) throw InvalidArgument(fmt::format("{}: '{}' is not finite", what, item));
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

State parse_state(const std::string& text, int dim, int order, const std::string& what) {
  return state_from_numbers(parse_numbers(text, what), dim, order, what);
}

VecX parse_position(const std::string& text, int dim, const std::string& what) {
  return position_from_numbers(parse_numbers(text, what), dim, what);
}

}  // namespace canopy::cli
