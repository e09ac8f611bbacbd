// libFuzzer target: the lattice build config (canopy::parse_build_config). An accepted
// config must validate.
#include <cstdint>
#include <string>

#include "canopy/lattice/config.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  canopy::BuildConfig cfg;
  try {
    cfg = canopy::parse_build_config(text, "fuzz.yaml");
  } catch (const canopy::Error&) {
    return 0;
  }
  try {
    cfg.validate();
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an accepted build config does not validate", e.what());
  }
  return 0;
}
