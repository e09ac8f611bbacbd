// libFuzzer target: the importer of the authors' JSON lattices
// (canopy::import_authors_lattice_text) and its report writers. An imported lattice must be
// writable as a canopy lattice file (the importer is what `canopy lattice import` writes).
#include <cstdint>
#include <string>

#include "canopy/lattice/io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  canopy::AuthorsImportOptions options;
  options.drop_limit_violations = (size & 1) != 0;  // both policies, chosen by the input
  canopy::AuthorsImportReport report;
  canopy::Lattice L;
  try {
    L = canopy::import_authors_lattice_text(text, "fuzz.json", options, &report);
  } catch (const canopy::Error&) {
    return 0;
  }
  (void)canopy::authors_report_json(report);
  (void)canopy::authors_report_text(report);
  std::string bytes;
  try {
    bytes = canopy::serialize_lattice(L);
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an imported lattice cannot be written", e.what());
  }
  try {
    (void)canopy::parse_lattice(bytes, "<imported>");
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an imported lattice does not read back", e.what());
  }
  return 0;
}
