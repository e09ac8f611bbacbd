// Maps: inflation (EDT), rasterisation, readers, point queries, forest generation.
//   build/<dir>/bench/map_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "canopy/map/generators.hpp"
#include "canopy/map/inflate.hpp"
#include "canopy/map/io.hpp"

namespace {

using namespace canopy;

const std::string kTrees = std::string(CANOPY_REFERENCE_DIR) + "/trees_dispersion_0.6.yaml";
const std::string kMission = std::string(CANOPY_SOURCE_DIR) + "/data/worlds/forest_sparse_to_dense.yaml";

const World& mission_world() {
  static const World w = generate(read_generator_config(kMission));
  return w;
}

void BM_LoadMplTrees(benchmark::State& state) {
  if (!std::filesystem::exists(kTrees)) return state.SkipWithError("reference map absent");
  for (auto _ : state) benchmark::DoNotOptimize(load_map(kTrees).grid.num_cells());
}
BENCHMARK(BM_LoadMplTrees)->Unit(benchmark::kMillisecond);

// The same forest as the authors shipped it: a ROS bag with one VoxelMap message.
void BM_LoadBagTrees(benchmark::State& state) {
  const std::string bag = std::string(CANOPY_REFERENCE_DIR) + "/trees_dispersion_0.6.bag";
  if (!std::filesystem::exists(bag)) return state.SkipWithError("reference bag absent");
  for (auto _ : state) benchmark::DoNotOptimize(load_map(bag).grid.num_cells());
}
BENCHMARK(BM_LoadBagTrees)->Unit(benchmark::kMillisecond);

void BM_InflateTrees(benchmark::State& state) {
  if (!std::filesystem::exists(kTrees)) return state.SkipWithError("reference map absent");
  const OccupancyGrid g = load_map(kTrees).grid;
  const double radius = static_cast<double>(state.range(0)) / 100.0;
  for (auto _ : state) benchmark::DoNotOptimize(inflate(g, radius).cells().data());
  state.counters["cells"] = static_cast<double>(g.num_cells());
}
BENCHMARK(BM_InflateTrees)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_RasterizeMission(benchmark::State& state) {
  const double res = static_cast<double>(state.range(0)) / 100.0;
  for (auto _ : state) benchmark::DoNotOptimize(rasterize(mission_world(), res).cells().data());
}
BENCHMARK(BM_RasterizeMission)->Arg(10)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_Inflate3D(benchmark::State& state) {
  // 200 x 200 x 40 cells, 1 % occupied.
  OccupancyGrid g(3, VecX::Zero(3), 0.1, {200, 200, 40});
  std::mt19937_64 rng(1);
  for (auto& c : g.cells()) c = static_cast<std::uint8_t>(rng() % 100 == 0 ? Cell::occupied : Cell::free);
  for (auto _ : state) benchmark::DoNotOptimize(inflate(g, 0.3).cells().data());
}
BENCHMARK(BM_Inflate3D)->Unit(benchmark::kMillisecond);

void BM_PointQuery(benchmark::State& state) {
  const OccupancyGrid g = inflate(rasterize(mission_world(), 0.1), 0.3);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ux(-1, 151), uy(-1, 31);
  std::vector<VecX> pts;
  for (int i = 0; i < 4096; ++i) pts.push_back(VecX(Eigen::Vector2d(ux(rng), uy(rng))));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(g.blocked(pts[i++ & 4095]));
}
BENCHMARK(BM_PointQuery);

void BM_WorldCollides(benchmark::State& state) {
  const World& w = mission_world();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(0, 150), uy(0, 30);
  std::vector<VecX> pts;
  for (int i = 0; i < 4096; ++i) pts.push_back(VecX(Eigen::Vector2d(ux(rng), uy(rng))));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world_collides(w, pts[i++ & 4095], 0.3));
  state.counters["trees"] = static_cast<double>(w.trees.size());
}
BENCHMARK(BM_WorldCollides);

void BM_GenerateMissionForest(benchmark::State& state) {
  const GeneratorConfig c = read_generator_config(kMission);
  for (auto _ : state) benchmark::DoNotOptimize(generate(c).trees.size());
}
BENCHMARK(BM_GenerateMissionForest)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
