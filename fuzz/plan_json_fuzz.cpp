// libFuzzer target: PLAN.json (canopy::parse_plan_json), then what `canopy verify` does with
// an accepted plan: verify_plan on a small raw map of the plan's dimension, with the plan's
// order and limits. An accepted plan must be well formed (solved -> segments; one dimension,
// the stated one; finite coefficients, durations >= 0) and its verification must end
// (no hang, no undefined behaviour) with a verdict.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "canopy/search/plan_io.hpp"
#include "canopy/search/verify.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = canopy_fuzz::accepted(
      data, size, [](const std::string& text) { return canopy::parse_plan_json(text, "fuzz.json"); });
  if (!parsed) return 0;
  canopy::PlanFile pf = std::move(*parsed);
  if (pf.dim != 2 && pf.dim != 3) canopy_fuzz::property_failed("accepted dim", std::to_string(pf.dim));
  if (pf.order != 2 && pf.order != 3) canopy_fuzz::property_failed("accepted order", std::to_string(pf.order));
  if (pf.status == "solved" && pf.trajectory.empty()) canopy_fuzz::property_failed("solved without segments", "");
  for (const auto& seg : pf.trajectory.segments()) {
    if (seg.dim() != pf.dim) canopy_fuzz::property_failed("segment dimension", "differs from dim");
    if (!(seg.duration() >= 0) || !std::isfinite(seg.duration())) canopy_fuzz::property_failed("segment duration", "");
    for (int i = 0; i < seg.dim(); ++i)
      for (int k = 0; k < seg.num_coeffs(); ++k)
        if (!std::isfinite(seg.coeff(i, k))) canopy_fuzz::property_failed("segment coefficient", "not finite");
  }
  if (pf.trajectory.empty()) return 0;

  // A 2 m x 2 m (x 2 m) map at 0.1 m with one blocked cell, as `canopy verify` would get.
  canopy::VecX origin = canopy::VecX::Constant(pf.dim, -1.0);
  canopy::OccupancyGrid map(pf.dim, origin, 0.1, {20, 20, pf.dim == 3 ? 20 : 1});
  map.set({10, 10, pf.dim == 3 ? 10 : 0}, canopy::Cell::occupied);
  canopy::VerifyOptions vo;
  vo.order = pf.order;
  vo.limits = pf.limits;
  vo.goal = canopy::VecX::Zero(pf.dim);
  canopy::VerifyReport rep;
  try {
    rep = canopy::verify_plan(pf.trajectory, map, vo);
  } catch (const canopy::Error& e) {
    canopy_fuzz::property_failed("verify_plan threw on an accepted plan", e.what());
  }
  if (rep.ok != rep.findings.empty()) canopy_fuzz::property_failed("verify verdict", rep.summary());
  (void)rep.summary();
  return 0;
}
