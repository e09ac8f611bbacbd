// libFuzzer target: canopy's binary lattice file (canopy::parse_lattice).
//
// Each input is parsed twice: as given, and with its trailing checksum recomputed, so that
// mutations reach the header and array parsers instead of stopping at the checksum. When a
// file is accepted, the lattice must serialise again (the writer validates what the reader
// validated), the bytes must read back to the same bytes, and its family must be usable.
#include <cstdint>
#include <string>

#include "canopy/lattice/io.hpp"
#include "fuzz_util.hpp"

namespace {

void exercise(const canopy::Lattice& L) {
  std::string bytes;
  try {
    bytes = canopy::serialize_lattice(L);
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("an accepted lattice file does not serialise", e.what());
  }
  canopy::Lattice again;
  try {
    again = canopy::parse_lattice(bytes, "<reserialised>");
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("a serialised lattice does not parse", e.what());
  }
  if (canopy::serialize_lattice(again) != bytes) canopy_fuzz::property_failed("round trip", "bytes differ");
  // Family accessors.
  for (std::size_t k = 1; k <= L.vertices.size() && k <= 8; ++k) (void)L.num_edges(k);
  if (!L.vertices.empty()) {
    (void)L.default_member();
    (void)L.vertices_for_dispersion(L.dispersion_list.back());
  }
  // Building a member from stored polynomials is cheap; re-solving BVPs only for tiny files.
  if (!L.vertices.empty() && (!L.segments.empty() || L.edges.size() <= 16)) {
    try {
      const auto g = L.graph(L.vertices.size());
      for (std::uint32_t i = 0; i < g->num_vertices(); ++i)
        for (const auto& e : g->out_edges(i))
          if (e.to >= g->num_vertices()) canopy_fuzz::property_failed("graph", "edge to a vertex out of range");
    } catch (const canopy::Error&) {
      // infinite dispersion, unsearchable, ...: documented refusals
    }
  }
}

void run(const std::string& bytes) {
  try {
    exercise(canopy::parse_lattice(bytes, "fuzz.lattice"));
  } catch (const canopy::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  run(bytes);
  canopy_fuzz::fix_lattice_checksum(bytes);
  run(bytes);
  return 0;
}
