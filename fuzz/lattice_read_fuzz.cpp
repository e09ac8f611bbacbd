// libFuzzer target: canopy::read_lattice on a file, i.e. the format detection by content and
// then either reader (canopy binary file or the authors' JSON), as `canopy` uses them.
#include <cstdint>
#include <string>

#include "canopy/lattice/io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  // Half of the inputs get a valid checksum so the binary path gets past it.
  if ((size & 1) != 0) canopy_fuzz::fix_lattice_checksum(bytes);
  const std::string path = canopy_fuzz::write_scratch("input.lattice", bytes.data(), bytes.size());
  try {
    (void)canopy::detect_lattice_format(path);
    (void)canopy::read_lattice(path);
  } catch (const canopy::Error&) {
  }
  return 0;
}
