// libFuzzer target: the lattice build config (canopy::parse_build_config). An accepted
// config must validate.
#include <cstdint>
#include <string>
#include <utility>

#include "canopy/lattice/config.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = canopy_fuzz::accepted(
      data, size, [](const std::string& text) { return canopy::parse_build_config(text, "fuzz.yaml"); });
  if (!parsed) return 0;
  canopy::BuildConfig cfg = std::move(*parsed);
  try {
    cfg.validate();
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an accepted build config does not validate", e.what());
  }
  return 0;
}
