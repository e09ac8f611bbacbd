// The mission loop's global planner on a whole authors'-clutter world (100 x 20 m at 0.1 m,
// grown by the 0.25 m robot radius, everything known): the old 0.25 m grid with JPS, the map's
// own grid with JPS, and the default 2D mission's own grid with the soft clearance (A*).
//   build/<dir>/bench/global_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "canopy/map/generators.hpp"
#include "canopy/map/inflate.hpp"
#include "canopy/map/world.hpp"
#include "canopy/mission/global_planner.hpp"

namespace {

using namespace canopy;

const std::string kClutter = std::string(CANOPY_SOURCE_DIR) + "/data/worlds/forest_authors_clutter.yaml";

const OccupancyGrid& grown_world() {
  static const OccupancyGrid g = inflate(rasterize(generate(read_generator_config(kClutter)), 0.1), 0.25);
  return g;
}

// state.range(0): 0 = 0.25 m JPS, 1 = 0.1 m JPS, 2 = 0.1 m soft clearance (cost 1 over 0.5 m).
void BM_GlobalPlanClutterWorld(benchmark::State& state) {
  GlobalPlannerOptions o;
  o.resolution = state.range(0) == 0 ? 0.25 : 0.1;
  if (state.range(0) == 2) o.clearance_cost = 1.0;
  GlobalPlanner gp(o);
  VecX from(2), goal(2);
  from << 2, 10;
  goal << 98, 10;
  double length = 0;
  std::uint64_t expansions = 0;
  for (auto _ : state) {
    const GlobalPath p = gp.plan(grown_world(), from, goal);
    benchmark::DoNotOptimize(p.waypoints.data());
    length = p.length;  // not DoNotOptimize(length): on a double lvalue it gave wrong values here
    expansions = p.expansions;
  }
  state.counters.insert({{"path_m", benchmark::Counter(length)}, {"expanded", benchmark::Counter(static_cast<double>(expansions))}});
}
BENCHMARK(BM_GlobalPlanClutterWorld)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
