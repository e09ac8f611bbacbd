#pragma once
// Shared helpers of the libFuzzer targets: a private scratch directory for readers that take
// a path, and the checksum repair that lets mutations of a canopy lattice file get past the
// checksum into the parser proper.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <unistd.h>

#include "canopy/core/error.hpp"

namespace canopy_fuzz {

/// What `parse(text)` makes of the fuzzer's bytes, or nothing when the reader rejects them with
/// a canopy::Error (the expected outcome for most inputs); any other exception escapes to
/// libFuzzer as a finding.
template <class Parse>
auto accepted(const std::uint8_t* data, std::size_t size, Parse parse)
    -> std::optional<decltype(parse(std::string()))> {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    return parse(text);
  } catch (const canopy::Error&) {
    return std::nullopt;
  }
}

/// A per-process directory under $TMPDIR (or /tmp), removed at normal exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl = std::string(t && *t ? t : "/tmp") + "/canopy_fuzz_XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(tmpl);
  }();
  return dir;
}

/// Writes bytes to scratch_dir()/name and returns the path.
inline std::string write_scratch(const std::string& name, const char* data, std::size_t size) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();
  return p.string();
}

inline void remove_scratch(const std::string& name) {
  std::error_code ec;
  std::filesystem::remove(scratch_dir() / name, ec);
}

/// FNV-1a 64, as the canopy lattice file's checksum (docs/formats.md, "Lattice file").
inline std::uint64_t fnv1a64(const char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

/// Overwrites the last 8 bytes with the checksum of everything before them (no-op when
/// shorter than 9 bytes).
inline void fix_lattice_checksum(std::string& bytes) {
  if (bytes.size() < 9) return;
  const std::size_t n = bytes.size() - 8;
  const std::uint64_t h = fnv1a64(bytes.data(), n);
  for (int i = 0; i < 8; ++i) bytes[n + static_cast<std::size_t>(i)] = static_cast<char>(h >> (8 * i));
}

/// A violated property of a reader (not an input error): abort so libFuzzer records the input.
[[noreturn]] inline void property_failed(const char* what, const std::string& detail) {
  std::fprintf(stderr, "canopy fuzz property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace canopy_fuzz
