// Plans on the authors' forest map (../shared/data/reference/trees_dispersion_0.6.yaml, skipped
// when absent) from (2, 5) at rest to (78, 5), with a lattice built by the greedy builder and
// with the input-sampling baseline at its defaults; every plan must pass verify_plan.
#include <gtest/gtest.h>

#include <filesystem>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/map/io.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/search/verify.hpp"

using namespace canopy;

namespace {

// The forest lattice of bench/plan_bench.cpp (tile 2 m: the gaps between the trees are ~1-2 m).
constexpr const char* kForestLattice = R"(
description: "search tests: 2D q=3 forest lattice, vmax 3, amax 3, tile 2 m"
dim: 2
order: 3
vmax: 3
amax: 3
rho: 10
max_duration: 20
pmax: 1
tiled: true
dispersion: both_ways
samples: 2000
seed: 3
edge_factor: 2
max_vertices: 32
family: [16, 32]
)";

VecX v2(double x, double y) {
  VecX p(2);
  p << x, y;
  return p;
}

}  // namespace

TEST(ReferenceForest, BothPlannersCrossTheAuthorsForest) {
  const std::string path = CANOPY_REFERENCE_DIR "/trees_dispersion_0.6.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference data absent: " << path;
  const MapData md = load_map(path);
  // The gaps between the map's trees are narrow: with a 0.3 m radius neither this lattice nor
  // the baseline's defaults get through (docs/results.md); the test plans a point robot.
  const double radius = 0.0;
  const OccupancyGrid map = planning_map(md.grid, radius);
  const Lattice lat = build_lattice(parse_build_config(kForestLattice, "forest (plan_heavy_test)"));
  LatticePlanner lattice(lat.graph(32));
  InputSamplingOptions bo;
  bo.dim = 2;
  bo.limits = lat.params.dynamics.limits;
  bo.rho = lat.params.rho;
  InputSamplingPlanner baseline(bo);
  for (Planner* p : {static_cast<Planner*>(&lattice), static_cast<Planner*>(&baseline)}) {
    PlanRequest r;
    r.map = &map;
    r.start = State::at_rest(v2(2, 5), 3);
    r.goal.position = v2(78, 5);
    r.goal.tolerance = 1.0;
    const PlanResult res = p->plan(r);
    ASSERT_TRUE(res.solved()) << p->name() << ": " << res.message;
    VerifyOptions vo;
    vo.robot_radius = radius;
    vo.order = 3;
    vo.limits = p->dynamics().limits;
    vo.goal = r.goal.position;
    vo.goal_tolerance = 1.0;
    vo.start = v2(2, 5);
    const VerifyReport rep = verify_plan(res.trajectory, md.grid, vo);
    EXPECT_TRUE(rep.ok) << p->name() << ": " << rep.summary();
  }
}
