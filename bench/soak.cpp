// Full soak run (issue 8): N seeded random planning queries (default 10 000) across both
// planners and every nasty case of tests/search/soak_driver.hpp, each checked against the
// planner contract; prints counts per status per planner, the worst collision-check budget
// overrun and the time. Exit 1 on any violation.
//   build/release/bench/soak [N] [SEED]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "search/soak_driver.hpp"

int main(int argc, char** argv) {
  using namespace canopy;
  const std::uint64_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 10000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const auto t0 = std::chrono::steady_clock::now();
  const Lattice lat = soak::soak_lattice();
  const auto t1 = std::chrono::steady_clock::now();
  soak::Driver driver(lat);
  soak::Tally t;
  for (std::uint64_t i = 0; i < n; ++i) driver.run(seed, i, t);
  const auto t2 = std::chrono::steady_clock::now();
  const double build_s = std::chrono::duration<double>(t1 - t0).count();
  const double run_s = std::chrono::duration<double>(t2 - t1).count();

  const char* statuses[] = {"solved", "budget_exhausted", "no_path", "invalid_start", "invalid_goal",
                            "invalid_request", "cancelled"};
  std::printf("soak: %llu queries, seed %llu\n\n| planner | queries |", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(seed));
  for (const char* s : statuses) std::printf(" %s |", s);
  std::printf("\n|---|---|");
  for (std::size_t i = 0; i < std::size(statuses); ++i) std::printf("---|");
  std::printf("\n");
  for (const char* p : {"lattice", "input-sampling"}) {
    std::printf("| %s | %llu |", p, static_cast<unsigned long long>(t.queries[p]));
    for (const char* s : statuses) std::printf(" %llu |", static_cast<unsigned long long>(t.status[p][s]));
    std::printf("\n");
  }
  std::printf("\nsolved plans verified by verify_plan: %llu\n", static_cast<unsigned long long>(t.verified));
  std::printf("collision-check budget stops: %llu; worst overrun %llu point queries (bound S = %llu of that query, "
              "worst overrun / S = %.3f)\n",
              static_cast<unsigned long long>(t.budget_stops), static_cast<unsigned long long>(t.worst_overrun),
              static_cast<unsigned long long>(t.overrun_bound), t.worst_overrun_fraction);
  std::printf("violations: %llu\n", static_cast<unsigned long long>(t.violations));
  for (const auto& f : t.findings) std::printf("  %s\n", f.c_str());
  std::printf("time: lattice build %.2f s, %llu queries %.2f s (%.3f ms per query)\n", build_s,
              static_cast<unsigned long long>(n), run_s, n ? 1e3 * run_s / static_cast<double>(n) : 0.0);
  return t.violations == 0 ? 0 : 1;
}
