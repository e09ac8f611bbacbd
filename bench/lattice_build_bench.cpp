// Lattice builder micro-benchmarks: the pruning bound, one greedy build of the test lattice and
// the fresh-sample dispersion estimate. The full builds (authors2d, forest2d) are timed with
// `canopy lattice build` under /usr/bin/time -v (docs/results.md, "Lattice builds").
#include <benchmark/benchmark.h>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/sampling.hpp"

namespace {

using namespace canopy;

LatticeParams forest_params() {
  LatticeParams p;
  p.dynamics.dim = 2;
  p.dynamics.order = 3;
  p.dynamics.limits.vmax = 5;
  p.dynamics.limits.amax = 3;
  p.rho = 10;
  p.pmax = 4;
  return p;
}

void BM_CostBound(benchmark::State& st) {
  const auto p = forest_params();
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto xs = dense_samples(p, solver, 256, 3).states;
  const CostBound bound(p);
  const double thr = static_cast<double>(st.range(0));
  std::size_t i = 0, pruned = 0;
  for (auto _ : st) {
    const bool b = bound.at_least(xs[i & 255], xs[(i * 7 + 3) & 255], thr);
    pruned += b;
    benchmark::DoNotOptimize(b);
    ++i;
  }
  st.counters["pruned"] = static_cast<double>(pruned) / static_cast<double>(i);
}
BENCHMARK(BM_CostBound)->Arg(20)->Arg(40)->Arg(80);

void BM_Solve(benchmark::State& st) {
  const auto p = forest_params();
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto xs = dense_samples(p, solver, 256, 3).states;
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(solver.solve(xs[i & 255], xs[(i * 7 + 3) & 255]));
    ++i;
  }
}
BENCHMARK(BM_Solve);

void BM_BuildTest2d(benchmark::State& st) {
  const auto cfg = read_build_config(CANOPY_SOURCE_DIR "/data/lattices/test2d.yaml");
  for (auto _ : st) benchmark::DoNotOptimize(build_lattice(cfg).edges.size());
}
BENCHMARK(BM_BuildTest2d)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
