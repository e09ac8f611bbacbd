// libFuzzer target: the world generator config (canopy::parse_generator_config). An accepted
// config must write and read back to the same text.
#include <cstdint>
#include <string>
#include <utility>

#include "canopy/map/generators.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = canopy_fuzz::accepted(
      data, size, [](const std::string& text) { return canopy::parse_generator_config(text, "fuzz.yaml"); });
  if (!parsed) return 0;
  canopy::GeneratorConfig cfg = std::move(*parsed);
  const std::string yaml = canopy::generator_config_to_yaml(cfg);
  std::string again;
  try {
    again = canopy::generator_config_to_yaml(canopy::parse_generator_config(yaml, "<written>"));
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("a written generator config does not read back", e.what() + std::string("\n") + yaml);
  }
  if (again != yaml) canopy_fuzz::property_failed("generator config round trip", yaml + "\n---\n" + again);
  return 0;
}
