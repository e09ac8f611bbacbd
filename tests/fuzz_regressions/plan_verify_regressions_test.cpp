// Regression tests for what plan_json_fuzz found (docs/fuzzing.md): PLAN.json files that the
// reader accepts (finite numbers, durations >= 0) but whose verification (what `canopy verify`
// runs) would sample 4e13 points (a hang) or convert an infinite sample count to an integer
// (undefined behaviour). verify_plan must answer quickly with a failed verdict naming why.
#include <gtest/gtest.h>

#include "common/test_helpers.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "canopy/search/plan_io.hpp"
#include "canopy/search/verify.hpp"

using canopy::test::with_watchdog;

namespace {

std::string input(const std::string& name) {
  return std::string(CANOPY_SOURCE_DIR) + "/tests/fuzz_regressions/inputs/" + name;
}


canopy::VerifyReport verify_file(const std::string& name) {
  const canopy::PlanFile pf = canopy::read_plan_json(input(name));
  canopy::OccupancyGrid map(2, canopy::VecX::Constant(2, -1.0), 0.1, {20, 20, 1});
  canopy::VerifyOptions vo;
  vo.order = pf.order;
  vo.limits = pf.limits;
  return canopy::verify_plan(pf.trajectory, map, vo);
}

bool has_finding(const canopy::VerifyReport& r, const std::string& part) {
  for (const auto& f : r.findings)
    if (f.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(PlanVerifyRegressions, AHugeDurationIsRefusedNotSampled) {
  with_watchdog("verify_plan(plan_huge_duration.json)", 60, [] {
    const canopy::VerifyReport r = verify_file("plan_huge_duration.json");
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(has_finding(r, "too many samples")) << r.summary();
    EXPECT_EQ(r.samples, 0u);
  });
}

TEST(PlanVerifyRegressions, AnInfiniteSpeedBoundIsRefused) {
  with_watchdog("verify_plan(plan_huge_coefficient.json)", 60, [] {
    const canopy::VerifyReport r = verify_file("plan_huge_coefficient.json");
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(has_finding(r, "too many samples")) << r.summary();
  });
}

TEST(PlanVerifyRegressions, ALong3DSegmentIsRefusedNotSampledForMinutes) {
  // plan_json_fuzz's timeout: a 3D plan whose one segment lasts 100 s, reaching 100 m/s:
  // 400 000 samples within the old sample cap, but each tests 11^3 cells of its window.
  with_watchdog("verify_plan(plan_3d_long_segment.json)", 60, [] {
    const canopy::PlanFile pf = canopy::read_plan_json(input("plan_3d_long_segment.json"));
    ASSERT_EQ(pf.dim, 3);
    canopy::OccupancyGrid map(3, canopy::VecX::Constant(3, -1.0), 0.1, {20, 20, 20});
    map.set({10, 10, 10}, canopy::Cell::occupied);
    canopy::VerifyOptions vo;
    vo.order = pf.order;
    vo.limits = pf.limits;
    const canopy::VerifyReport r = canopy::verify_plan(pf.trajectory, map, vo);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(has_finding(r, "too many samples")) << r.summary();
    EXPECT_EQ(r.samples, 0u);
  });
}

TEST(PlanVerifyRegressions, AnOrdinaryPlanIsStillSampled) {
  // The cap is far above any real plan: 1.2 m in 4 s at 0.025 m spacing is 49 samples.
  canopy::PolySegment s(2, 6, 4.0);
  s.coeff(0, 0) = -0.6;  // (-0.6, 0) -> (0.6, 0) at 0.3 m/s, 0.4 m from the blocked outside
  s.coeff(0, 1) = 0.3;
  canopy::Trajectory t;
  t.append(s);
  canopy::OccupancyGrid map(2, canopy::VecX::Constant(2, -1.0), 0.1, {20, 20, 1});
  const canopy::VerifyReport r = canopy::verify_plan(t, map, canopy::VerifyOptions{});
  EXPECT_TRUE(r.ok) << r.summary();
  EXPECT_EQ(r.samples, 49u);
}

TEST(PlanVerifyRegressions, OverflowingCoefficientsFailTheLimitCheck) {
  // Finite coefficients whose derivatives overflow: 2e308 t and -3e308 t^2 are +inf and -inf,
  // so the velocity extremum can come out NaN; a NaN must fail the limit, not slip past
  // `m > bound`. The plan fails whatever else verify finds.
  canopy::PolySegment s(2, 4, 10.0);
  s.coeff(0, 2) = 1e308;
  s.coeff(0, 3) = -1e308;
  canopy::Trajectory t;
  t.append(s);
  canopy::OccupancyGrid map(2, canopy::VecX::Constant(2, -1.0), 0.1, {20, 20, 1});
  canopy::VerifyOptions vo;
  vo.order = 3;
  vo.limits = canopy::Limits{5.0, 5.0, canopy::kInf};
  with_watchdog("verify_plan(overflowing coefficients)", 60, [&] {
    const canopy::VerifyReport r = canopy::verify_plan(t, map, vo);
    EXPECT_FALSE(r.ok) << r.summary();
    EXPECT_TRUE(has_finding(r, "velocity nan on axis 0 exceeds the limit")) << r.summary();
  });
}
