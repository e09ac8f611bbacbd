// Edge checks of the lattice planner (issue 14, "cheap edge checks"): the shipped dense-clutter
// lattice's edges (data/lattices/trees2d.yaml, default member, built once and cached under
// build/) at random anchors in a seeded 60 x 60 m forest (about 200 trunks, radius 0.3 m robot,
// 0.1 m cells), checked three ways with the same conservative guarantee:
//   Dense    - samples every half cell;
//   Traced   - sphere tracing on the clearance field (the planners' check before);
//   Bounded  - the precomputed bounding-sphere tree of each edge, then sphere tracing of the
//              pieces it cannot clear (the lattice planner's check now).
// One iteration is one edge check, so the time column is ns per check. Counters: point queries
// per check, and the
// fraction of edges found free (equal for Traced and Bounded up to the sampling margin).
//   build/release/bench/edge_check_bench
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"
#include "canopy/map/generators.hpp"
#include "canopy/map/world.hpp"
#include "canopy/search/collision.hpp"

using namespace canopy;

namespace {

struct Setup {
  LatticeGraphPtr graph;
  OccupancyGrid map;
  ClearanceField field;
  std::vector<std::pair<std::size_t, VecX>> cases;  // (edge, anchor)
  std::vector<float> speed;
  std::vector<SegmentBounds> bounds;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup out;
    const std::string cache = CANOPY_SOURCE_DIR "/build/edge_check_bench_trees2d.lattice";
    Lattice lat;
    try {
      lat = read_lattice(cache);
    } catch (const Error&) {
      lat = build_lattice(read_build_config(CANOPY_SOURCE_DIR "/data/lattices/trees2d.yaml"));
      std::filesystem::create_directories(CANOPY_SOURCE_DIR "/build");
      write_lattice(lat, cache);
    }
    out.graph = lat.graph(lat.default_member());
    ForestConfig fc;
    fc.lower = VecX::Zero(2);
    fc.upper = VecX::Constant(2, 60.0);
    fc.seed = 7;
    fc.radius.mean = 0.3;
    fc.radius.stddev = 0.1;
    fc.radius.min = 0.15;
    fc.radius.max = 0.6;
    fc.regions = {{0, 60, {DensitySpec::Kind::trees_per_m2, 0.055}}};
    const World w = generate_forest(fc);
    out.map = planning_map(rasterize(w, 0.1), 0.3);
    out.field = ClearanceField(out.map);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> pos(8.0, 52.0);
    std::uniform_int_distribution<std::size_t> edge(0, out.graph->num_edges() - 1);
    for (int i = 0; i < 4000; ++i) {
      VecX a(2);
      a << pos(rng), pos(rng);
      out.cases.emplace_back(edge(rng), a);
    }
    for (std::size_t e = 0; e < out.graph->num_edges(); ++e) {
      out.speed.push_back(static_cast<float>(speed_bound(out.graph->segment(e)) * (1 + 1e-6) + 1e-9));
      out.bounds.push_back(bound_segment(out.graph->segment(e), out.speed.back()));
    }
    return out;
  }();
  return s;
}

enum class Mode { dense, traced, bounded };

void run(benchmark::State& state, Mode mode) {
  const Setup& s = setup();
  const CollisionChecker checker({}, mode == Mode::dense ? nullptr : &s.field);
  std::uint64_t checks = 0, edges = 0, free = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [e, anchor] = s.cases[i];
    i = (i + 1) % s.cases.size();
    const PolySegment& seg = s.graph->segment(e);
    const bool ok = mode == Mode::bounded ? checker.segment_free(s.map, seg, anchor, s.speed[e], s.bounds[e], checks)
                                          : checker.segment_free(s.map, seg, anchor, s.speed[e], checks);
    benchmark::DoNotOptimize(ok);
    ++edges;
    free += ok ? 1 : 0;
  }
  state.counters["queries_per_check"] = static_cast<double>(checks) / static_cast<double>(edges);
  state.counters["free_fraction"] = static_cast<double>(free) / static_cast<double>(edges);
}

void BM_EdgeCheck_Dense(benchmark::State& s) { run(s, Mode::dense); }
void BM_EdgeCheck_Traced(benchmark::State& s) { run(s, Mode::traced); }
void BM_EdgeCheck_Bounded(benchmark::State& s) { run(s, Mode::bounded); }
BENCHMARK(BM_EdgeCheck_Dense);
BENCHMARK(BM_EdgeCheck_Traced);
BENCHMARK(BM_EdgeCheck_Bounded);

}  // namespace

BENCHMARK_MAIN();
