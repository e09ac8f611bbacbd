// Seed states: placed right after the rest state, the greedy fill continues from them, the
// recorded dispersion stays the exact sup over the samples, and they survive the lattice file.
#include "canopy/lattice/seeds.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"
#include "canopy/lattice/sampling.hpp"
#include "lattice/lattice_test_util.hpp"

namespace canopy {
namespace {

Dynamics dyn2(double vmax = 3, double amax = 3) {
  Dynamics d;
  d.dim = 2;
  d.order = 3;
  d.limits.vmax = vmax;
  d.limits.amax = amax;
  return d;
}

TEST(SeedStates, HeadingsAreUnitAndEvenlySpaced) {
  const auto h = heading_directions(2, 8);
  ASSERT_EQ(h.size(), 8u);
  for (std::size_t k = 0; k < h.size(); ++k) {
    EXPECT_NEAR(h[k].norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::atan2(h[k][1], h[k][0]), std::remainder(2 * M_PI * static_cast<double>(k) / 8, 2 * M_PI), 1e-12);
  }
  EXPECT_EQ(h[0][1], 0.0);  // exact axis
  EXPECT_EQ(heading_directions(3, 6).size(), 6u);
  EXPECT_EQ(heading_directions(3, 18).size(), 18u);
  EXPECT_EQ(heading_directions(3, 26).size(), 26u);
  for (const auto& u : heading_directions(3, 26)) EXPECT_NEAR(u.norm(), 1.0, 1e-12);
  EXPECT_THROW(heading_directions(3, 16), InvalidArgument);
  EXPECT_THROW(heading_directions(2, 0), InvalidArgument);
}

TEST(SeedStates, CruiseIsClippedToTheBoxAndHasNoAcceleration) {
  SeedSpec s;
  s.cruise.speeds = {2, kInf};
  s.cruise.headings = 8;
  const auto states = seed_states(s, dyn2(3));
  // 8 headings x 2 speeds, all distinct (the box edge differs from 2 m/s on every heading).
  ASSERT_EQ(states.size(), 16u);
  for (const auto& x : states) {
    EXPECT_EQ(VecX(x.pos()).norm(), 0.0);
    EXPECT_EQ(VecX(x.acc()).norm(), 0.0);
    EXPECT_TRUE(dyn2(3).admits(x));
  }
  // .inf along +x is the box edge 3 m/s; along the diagonal it is (3, 3).
  EXPECT_DOUBLE_EQ(states[8](1, 0), 3.0);
  EXPECT_DOUBLE_EQ(states[8](1, 1), 0.0);
  EXPECT_NEAR(states[9](1, 0), 3.0, 1e-12);
  EXPECT_NEAR(states[9](1, 1), 3.0, 1e-12);
}

TEST(SeedStates, FractionsAreOfTheBoxEdgeAlongEachHeading) {
  SeedSpec s;
  s.cruise.fractions = {0.98};
  s.cruise.headings = 8;
  const auto states = seed_states(s, dyn2(3));
  ASSERT_EQ(states.size(), 8u);
  EXPECT_NEAR(states[0](1, 0), 0.98 * 3, 1e-12);  // +x
  EXPECT_NEAR(states[1](1, 0), 0.98 * 3, 1e-12);  // the diagonal: both axes at 0.98 vmax
  EXPECT_NEAR(states[1](1, 1), 0.98 * 3, 1e-12);
  s.cruise.fractions = {1.5};
  EXPECT_THROW(s.validate(dyn2()), InvalidArgument);
  s.cruise.fractions = {0};
  EXPECT_THROW(s.validate(dyn2()), InvalidArgument);
}

TEST(SeedStates, BrakingDeceleratesAlongTheHeadingAndDuplicatesAreDropped) {
  SeedSpec s;
  s.braking.speeds = {1, 1};  // the same speed twice: kept once
  s.braking.headings = 4;
  s.braking.deceleration = 10;  // above amax 3: clipped per axis
  const auto states = seed_states(s, dyn2(3, 3));
  ASSERT_EQ(states.size(), 4u);
  EXPECT_DOUBLE_EQ(states[0](1, 0), 1.0);
  EXPECT_DOUBLE_EQ(states[0](2, 0), -3.0);
  for (const auto& x : states) EXPECT_NEAR(VecX(x.vel()).dot(VecX(x.acc())), -3.0, 1e-12);
}

TEST(SeedStates, RejectsBadSpecs) {
  SeedSpec s;
  s.cruise.speeds = {-1};
  s.cruise.headings = 4;
  EXPECT_THROW(s.validate(dyn2()), InvalidArgument);
  s.cruise.speeds = {1};
  s.cruise.headings = 0;
  EXPECT_THROW(s.validate(dyn2()), InvalidArgument);
  SeedSpec b;
  b.braking.speeds = {1};
  b.braking.headings = 4;  // no deceleration
  EXPECT_THROW(b.validate(dyn2()), InvalidArgument);
  SeedSpec u;
  State fast(2, 3);
  fast(1, 0) = 4;  // above vmax 3
  u.states = {fast};
  EXPECT_THROW(u.validate(dyn2()), InvalidArgument);
  u.states = {State(3, 3)};
  EXPECT_THROW(u.validate(dyn2()), InvalidArgument);
}

TEST(SeedStates, JsonRoundTrip) {
  SeedSpec s;
  s.cruise.speeds = {1.5, kInf};
  s.cruise.fractions = {0.5, 0.98};
  s.cruise.headings = 16;
  s.braking.speeds = {2};
  s.braking.headings = 8;
  s.braking.deceleration = 1.5;
  State x(2, 3);
  x(0, 0) = 0.5;
  x(1, 1) = -1;
  s.states = {x};
  const SeedSpec r = SeedSpec::from_json(s.to_json(), dyn2());
  EXPECT_EQ(r.to_json(), s.to_json());
  const auto a = seed_states(s, dyn2()), b = seed_states(r, dyn2());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
}

BuildConfig seeded_config() {
  BuildConfig cfg = test::tiny_config();
  cfg.seeds.cruise.speeds = {1.5, kInf};
  cfg.seeds.cruise.headings = 4;
  cfg.max_vertices = 14;
  cfg.family = {9, 14};
  return cfg;
}

TEST(SeededBuild, SeedsFollowTheRestStateAndTheDispersionStaysExact) {
  const BuildConfig cfg = seeded_config();
  const Lattice lat = build_lattice(cfg);
  const auto seeds = seed_states(cfg.seeds, cfg.params.dynamics);
  ASSERT_EQ(seeds.size(), 8u);
  ASSERT_EQ(lat.num_seeds, 8u);
  ASSERT_EQ(lat.vertices.size(), 14u);
  EXPECT_EQ(lat.vertices[0], State(2, 3));
  for (std::size_t i = 0; i < seeds.size(); ++i) EXPECT_EQ(lat.vertices[i + 1], seeds[i]) << i;
  // The recorded dispersion of every prefix equals the coverage of the samples recomputed from
  // scratch (coverage_costs is checked against brute force in builder_test).
  const auto& p = lat.params;
  const BvpSolver solver(p.dynamics, p.bvp_options());
  const auto samples = dense_samples(p, solver, p.samples, p.seed).states;
  for (std::size_t k : {1u, 5u, 9u, 12u, 14u}) {
    const std::vector<State> prefix(lat.vertices.begin(), lat.vertices.begin() + static_cast<std::ptrdiff_t>(k));
    const auto cov = coverage_costs(p, prefix, samples);
    EXPECT_EQ(*std::max_element(cov.begin(), cov.end()), lat.dispersion_list[k - 1]) << "k = " << k;
  }
  // After the seeds the fill is greedy again: vertex 9 is the worst-covered sample of the first 9.
  const std::vector<State> first9(lat.vertices.begin(), lat.vertices.begin() + 9);
  const auto cov9 = coverage_costs(p, first9, samples);
  const auto worst = std::max_element(cov9.begin(), cov9.end()) - cov9.begin();
  EXPECT_EQ(lat.vertices[9], samples[static_cast<std::size_t>(worst)]);
}

TEST(SeededBuild, LatticeFileKeepsTheSeeds) {
  const Lattice lat = build_lattice(seeded_config());
  const auto path = (std::filesystem::temp_directory_path() / "canopy_seeded_test.lattice").string();
  write_lattice(lat, path);
  const Lattice back = read_lattice(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.num_seeds, lat.num_seeds);
  EXPECT_EQ(back.seeds.to_json(), lat.seeds.to_json());
  ASSERT_EQ(back.vertices.size(), lat.vertices.size());
  for (std::size_t i = 0; i < lat.vertices.size(); ++i) EXPECT_EQ(back.vertices[i], lat.vertices[i]);
}

TEST(SeededBuild, ConfigKeysAndErrors) {
  const std::string base =
      "dim: 2\norder: 3\nvmax: 3\namax: 3\nrho: 10\npmax: 2\ntiled: true\ndispersion: both_ways\n"
      "samples: 100\nseed: 1\nmax_vertices: 20\nfamily: [12, 20]\n";
  const BuildConfig ok =
      parse_build_config(base + "seeds:\n  cruise: {speeds: [1, .inf], headings: 4}\n"
                                "  braking: {speeds: [2], headings: 2, deceleration: 1}\n"
                                "  states: [[0, 0, 1, 1, 0, 0]]\n",
                         "ok.yaml");
  EXPECT_EQ(seed_states(ok.seeds, ok.params.dynamics).size(), 8u + 2u + 1u);
  EXPECT_TRUE(std::isinf(ok.seeds.cruise.speeds[1]));
  auto expect_error = [&](const std::string& seeds, const std::string& field) {
    try {
      parse_build_config(base + seeds, "bad.yaml");
      ADD_FAILURE() << "accepted: " << seeds;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expect_error("seeds:\n  cruise: {speeds: [1], headings: 4, colour: red}\n", "seeds.cruise.colour");
  expect_error("seeds:\n  cruise: {speeds: [], headings: 4}\n", "seeds.cruise.speeds");
  expect_error("seeds:\n  cruise: {headings: 4}\n", "seeds.cruise.speeds");
  expect_error("seeds:\n  cruise: {fractions: [1.2], headings: 4}\n", "seeds");
  expect_error("seeds:\n  cruise: {speeds: [1], headings: 4.5}\n", "seeds.cruise.headings");
  expect_error("seeds:\n  braking: {speeds: [1], headings: 4}\n", "seeds.braking.deceleration");
  expect_error("seeds:\n  states: [[0, 0, 9, 0, 0, 0]]\n", "seeds");
  expect_error("seeds:\n  states: [[0, 0, 1]]\n", "seeds.states[0]");
  expect_error("seeds:\n  sideways: {}\n", "seeds.sideways");
  // A member smaller than the seeds (1 rest + 16 cruise states) is rejected.
  expect_error("seeds:\n  cruise: {speeds: [1, 2], headings: 8}\n", "family[0]");
}

}  // namespace
}  // namespace canopy
