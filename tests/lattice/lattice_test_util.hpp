#pragma once
// Tiny lattice configs shared by the builder and family tests (built once per process).
#include <map>
#include <mutex>

#include "canopy/lattice/builder.hpp"

namespace canopy::test {

inline BuildConfig tiny_config(DispersionKind kind = DispersionKind::both_ways, bool tiled = true, int dim = 2,
                               int order = 3) {
  BuildConfig cfg;
  cfg.source = "tiny";
  cfg.params.dynamics.dim = dim;
  cfg.params.dynamics.order = order;
  cfg.params.dynamics.limits.vmax = 3;
  cfg.params.dynamics.limits.amax = 3;
  cfg.params.rho = 10;
  cfg.params.max_duration = 20;
  cfg.params.pmax = 2;
  cfg.params.tiled = tiled;
  cfg.params.dispersion = kind;
  cfg.params.samples = 120;
  cfg.params.seed = 3;
  cfg.params.edge_factor = 2;
  cfg.max_vertices = 16;
  cfg.family = {4, 8, 16};
  cfg.params.software_version = "test";
  return cfg;
}

/// Built once per (kind, tiled) and kept for the whole test process.
inline const BuildResult& tiny_build(DispersionKind kind = DispersionKind::both_ways, bool tiled = true) {
  static std::mutex mu;
  static std::map<std::pair<int, bool>, BuildResult> cache;
  std::lock_guard lock(mu);
  const auto key = std::make_pair(static_cast<int>(kind), tiled);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, build_lattice_with_report(tiny_config(kind, tiled))).first;
  return it->second;
}

}  // namespace canopy::test
