// `canopy fly MAP` with no other flag on the authors' forest map
// (../shared/data/reference/trees_dispersion_0.6.yaml, skipped when absent): the default 2D
// mission, start and goal from the file, succeeds (the map_server form of the same map, with
// --start and --goal, flies the identical mission: docs/results.md, "Fly anywhere"; overrides on maps are
// tested in runs_test.cpp). Heavy: 10-20 s in Release.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "canopy/experiments/runs.hpp"
#include "canopy/map/io.hpp"

namespace canopy {
namespace {

namespace fs = std::filesystem;

TEST(FlyMaps, TheAuthorsForestMapWithTheDefaultMission) {
  const std::string path = CANOPY_REFERENCE_DIR "/trees_dispersion_0.6.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << "reference data absent: " << path;
  LatticeProvider lattices(CANOPY_BINARY_DIR "/lattice-cache");
  FlyJob job;
  job.world_path = path;
  const FlyOutput f = run_fly(job, lattices);
  // Stuck at x = 45 until the local goal kept no margin on the window's sides on the map's edge.
  EXPECT_EQ(f.result.outcome, MissionOutcome::success) << f.result.message;
  EXPECT_EQ(fs::path(f.mission_path).filename(), "default.yaml");
  EXPECT_GE(f.result.min_clearance, 0.0);
  const MapData md = load_map(path);
  ASSERT_TRUE(md.start && md.goal);
  EXPECT_EQ(f.result.start, *md.start);
  EXPECT_EQ(f.result.goal, *md.goal);
}

}  // namespace
}  // namespace canopy
