// Reduced soak run (issue 8): a few hundred seeded random queries across both planners and
// every nasty case of soak_driver.hpp; the full 10 000 is bench/soak.cpp (docs/results.md).
#include <gtest/gtest.h>

#include "soak_driver.hpp"

using namespace canopy;

namespace {

const Lattice& lattice() {
  static const Lattice lat = soak::soak_lattice();
  return lat;
}

void run_soak(std::uint64_t seed, std::uint64_t n, soak::Tally& t) {
  soak::Driver driver(lattice());
  for (std::uint64_t i = 0; i < n; ++i) driver.run(seed, i, t);
}

std::string findings(const soak::Tally& t) {
  std::string s;
  for (const auto& f : t.findings) s += f + "\n";
  return s;
}

}  // namespace

TEST(Soak, EveryQueryKeepsThePlannerContract) {
  soak::Tally t;
  run_soak(1, 400, t);
  EXPECT_EQ(t.violations, 0u) << findings(t);
  // The run must reach every status for both planners, or it tests less than it claims.
  for (const char* planner : {"lattice", "input-sampling"}) {
    for (const char* status :
         {"solved", "budget_exhausted", "no_path", "invalid_start", "invalid_goal", "invalid_request", "cancelled"})
      EXPECT_GT(t.status[planner][status], 0u) << planner << " never ended " << status;
  }
  EXPECT_GT(t.verified, 20u);
  EXPECT_GT(t.budget_stops, 20u);
}

TEST(Soak, TheSameSeedGivesTheSameTally) {
  soak::Tally a, b;
  run_soak(7, 60, a);
  run_soak(7, 60, b);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.worst_overrun, b.worst_overrun);
  EXPECT_EQ(a.violations, 0u) << findings(a);
}
