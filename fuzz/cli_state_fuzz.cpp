// libFuzzer target: the command line's number lists and states (canopy::cli::parse_numbers,
// parse_state, parse_position in apps/canopy/cli_util.cpp). The first byte picks d and q; the
// rest is the argument text. Accepted values must be finite and of the right shape.
#include <cmath>
#include <cstdint>
#include <string>

#include "cli_util.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int dim = 2 + (data[0] & 1), order = 2 + ((data[0] >> 1) & 1);
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const auto v = canopy::cli::parse_numbers(text, "--numbers");
    if (v.empty()) canopy_fuzz::property_failed("parse_numbers", "empty list accepted");
    for (double x : v)
      if (!std::isfinite(x)) canopy_fuzz::property_failed("parse_numbers", "non-finite value accepted");
  } catch (const canopy::Error&) {
  }
  try {
    const canopy::State s = canopy::cli::parse_state(text, dim, order, "--start");
    if (s.dim() != dim || s.order() != order) canopy_fuzz::property_failed("parse_state", "wrong shape");
  } catch (const canopy::Error&) {
  }
  try {
    const canopy::VecX p = canopy::cli::parse_position(text, dim, "--goal");
    if (p.size() != dim || !p.allFinite()) canopy_fuzz::property_failed("parse_position", "bad position");
  } catch (const canopy::Error&) {
  }
  return 0;
}
