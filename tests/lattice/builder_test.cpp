#include "canopy/lattice/builder.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <set>
#include <tuple>

#include "canopy/lattice/io.hpp"
#include "canopy/lattice/sampling.hpp"
#include "lattice/lattice_test_util.hpp"

namespace canopy {
namespace {

using test::tiny_build;
using test::tiny_config;

const DispersionKind kKinds[] = {DispersionKind::to_graph, DispersionKind::symmetric, DispersionKind::both_ways};

TEST(Builder, ZeroStateFirstAndDispersionNonIncreasing) {
  for (const auto kind : kKinds) {
    SCOPED_TRACE(to_string(kind));
    const auto& r = tiny_build(kind);
    const Lattice& lat = r.lattice;
    ASSERT_EQ(lat.vertices.size(), 16u);
    ASSERT_EQ(lat.dispersion_list.size(), 16u);
    EXPECT_EQ(lat.vertices[0], State(2, 3));
    for (std::size_t k = 1; k < lat.dispersion_list.size(); ++k)
      EXPECT_LE(lat.dispersion_list[k], lat.dispersion_list[k - 1]) << "k = " << k;
    // The viability rule makes even the zero state alone cover every sample.
    EXPECT_TRUE(std::isfinite(lat.dispersion_list[0]));
    EXPECT_EQ(r.report.first_finite, 1u);
    EXPECT_EQ(r.report.samples, 120u);
    EXPECT_EQ(r.report.candidates, r.report.samples + r.report.samples_excluded);
    EXPECT_EQ(lat.family, (std::vector<std::uint32_t>{4, 8, 16}));
    EXPECT_EQ(lat.params.samples, 120u);
  }
}

/// Brute force, no pruning at all: per sample and vertex, the minimum over the vertex's tile
/// copies of C(x, v), C(v, x) and max of both.
struct PerVertex {
  double to = kInf, from = kInf, sym = kInf;
};

std::vector<PerVertex> brute_row(const BvpSolver& solver, const LatticeParams& p, const std::vector<State>& vs,
                                 const State& x) {
  const auto shifts = tile_shifts(p);
  std::vector<PerVertex> row(vs.size());
  for (std::size_t i = 0; i < vs.size(); ++i) {
    if (vs[i] == x) {
      row[i] = PerVertex{0, 0, 0};
      continue;
    }
    for (const auto& s : shifts) {
      const State v = vs[i].translated(s.shift);
      const auto a = solver.solve(x, v), b = solver.solve(v, x);
      if (a.ok()) row[i].to = std::min(row[i].to, a.cost);
      if (b.ok()) row[i].from = std::min(row[i].from, b.cost);
      if (a.ok() && b.ok()) row[i].sym = std::min(row[i].sym, std::max(a.cost, b.cost));
    }
  }
  return row;
}

/// Distance of the sample to the first k vertices in the lattice's definition.
double brute_distance(DispersionKind kind, const std::vector<PerVertex>& row, std::size_t k) {
  double to = kInf, from = kInf, sym = kInf;
  for (std::size_t i = 0; i < k; ++i) {
    to = std::min(to, row[i].to);
    from = std::min(from, row[i].from);
    sym = std::min(sym, row[i].sym);
  }
  switch (kind) {
    case DispersionKind::to_graph: return to;
    case DispersionKind::symmetric: return sym;
    case DispersionKind::both_ways: return std::max(to, from);
  }
  return kInf;
}

TEST(Builder, RecordedDispersionMatchesTheDefinitionExactly) {
  for (const auto kind : kKinds) {
    for (const bool tiled : {true, false}) {
      if (!tiled && kind != DispersionKind::both_ways) continue;
      SCOPED_TRACE(std::string(to_string(kind)) + (tiled ? " tiled" : " untiled"));
      const Lattice& lat = tiny_build(kind, tiled).lattice;
      const auto& p = lat.params;
      const BvpSolver solver(p.dynamics, p.bvp_options());
      const auto samples = dense_samples(p, solver, p.samples, p.seed).states;
      std::vector<std::vector<PerVertex>> rows(samples.size());
      tbb::parallel_for(std::size_t{0}, samples.size(),
                        [&](std::size_t i) { rows[i] = brute_row(solver, p, lat.vertices, samples[i]); });
      for (std::size_t k = 1; k <= lat.vertices.size(); ++k) {
        double worst = -1;
        std::size_t arg = 0;
        for (std::size_t i = 0; i < samples.size(); ++i) {
          const double dist = brute_distance(kind, rows[i], k);
          if (dist > worst) {
            worst = dist;
            arg = i;
          }
        }
        EXPECT_EQ(worst, lat.dispersion_list[k - 1]) << "k = " << k;
        // Greedy: the next vertex is the worst covered sample (lowest index on ties).
        if (k < lat.vertices.size()) {
          EXPECT_EQ(lat.vertices[k], samples[arg]) << "k = " << k;
        }
      }
      // coverage_costs agrees with the brute force too.
      const std::vector<State> first5(lat.vertices.begin(), lat.vertices.begin() + 5);
      const auto cov = coverage_costs(p, first5, samples);
      for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(cov[i], brute_distance(kind, rows[i], 5));
    }
  }
}

TEST(Builder, EdgesAreExactlyThoseUnderTheThreshold) {
  // Every pair (i, j, tile) is solved: the stored edges must be exactly those feasible with
  // cost <= edge_factor x dispersion of the smallest prefix holding both (none lost to pruning),
  // and each stored cost and polynomial re-solves to itself.
  for (const bool tiled : {true, false}) {
    SCOPED_TRACE(tiled ? "tiled" : "untiled");
    const Lattice& lat = tiny_build(DispersionKind::both_ways, tiled).lattice;
    const auto& p = lat.params;
    const BvpSolver solver(p.dynamics, p.bvp_options());
    const auto shifts = tile_shifts(p);
    std::set<std::tuple<std::uint32_t, std::uint32_t, TileOffset>> expected, stored;
    const std::size_t n = lat.vertices.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        for (const auto& s : shifts) {
          if (i == j && s.shift.norm() == 0) continue;
          const auto r = solver.solve(lat.vertices[i], lat.vertices[j].translated(s.shift));
          const double thr = p.edge_factor * lat.dispersion_list[std::max(i, j)];
          if (r.ok() && r.cost <= thr)
            expected.insert({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), s.tile});
        }
    ASSERT_EQ(lat.segments.size(), lat.edges.size());
    for (std::size_t e = 0; e < lat.edges.size(); ++e) {
      const auto& ed = lat.edges[e];
      stored.insert({ed.from, ed.to, ed.tile});
      if (!tiled) {
        EXPECT_EQ(ed.tile, (TileOffset{0, 0, 0}));
      }
      VecX shift = VecX::Zero(2);
      for (int a = 0; a < 2; ++a) shift[a] = 2 * p.pmax * ed.tile[static_cast<std::size_t>(a)];
      const State to = lat.vertices[ed.to].translated(shift);
      const auto r = solver.solve(lat.vertices[ed.from], to);
      ASSERT_TRUE(r.ok());
      EXPECT_NEAR(r.cost, ed.cost, 1e-12 * ed.cost);
      EXPECT_NEAR(r.duration, ed.duration, 1e-12 * ed.duration);
      const auto& seg = lat.segments[e];
      EXPECT_NEAR(seg.duration(), ed.duration, 1e-12);
      EXPECT_LT(seg.state_at(0, 3).max_abs_diff(lat.vertices[ed.from]), 1e-9);
      EXPECT_LT(seg.state_at(seg.duration(), 3).max_abs_diff(to), 1e-6);
      if (e > 0) {
        const auto& pr = lat.edges[e - 1];
        EXPECT_LT(std::tie(pr.from, pr.to, pr.tile), std::tie(ed.from, ed.to, ed.tile));  // sorted
      }
    }
    EXPECT_EQ(stored, expected);
    EXPECT_GT(stored.size(), 0u);
  }
}

TEST(Builder, IdenticalOnOneAndTwoThreads) {
  auto cfg = tiny_config(DispersionKind::both_ways, true);
  cfg.params.samples = 90;
  cfg.max_vertices = 12;
  cfg.family = {6, 12};
  std::string bytes[2];
  Lattice lats[2];
  for (int t = 0; t < 2; ++t) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t + 1));
    lats[t] = build_lattice(cfg);
    bytes[t] = serialize_lattice(lats[t]);
  }
  EXPECT_EQ(lats[0].vertices, lats[1].vertices);
  EXPECT_EQ(lats[0].dispersion_list, lats[1].dispersion_list);
  ASSERT_EQ(lats[0].edges.size(), lats[1].edges.size());
  EXPECT_EQ(bytes[0], bytes[1]);
}

TEST(Builder, FreshSampleEstimateWithinStatedRatio) {
  // As many fresh samples as the builder used, from another seed: the sup over other points
  // may exceed the recorded value, but not by much. Stated bound for these tiny lattices: 2.
  const Lattice& lat = tiny_build(DispersionKind::both_ways, true).lattice;
  for (const std::size_t k : {4u, 16u}) {
    const auto est = estimate_dispersion(lat, k, lat.params.samples, 1234);
    EXPECT_EQ(est.samples, lat.params.samples);
    EXPECT_EQ(est.recorded_dispersion, lat.dispersion_list[k - 1]);
    EXPECT_GT(est.ratio, 0.5) << "k = " << k;
    EXPECT_LT(est.ratio, 2.0) << "k = " << k;
  }
  // On the builder's own samples the estimate is the recorded value exactly.
  const auto own = estimate_dispersion(lat, 16, lat.params.samples, lat.params.seed);
  EXPECT_EQ(own.dispersion, own.recorded_dispersion);
  EXPECT_THROW(estimate_dispersion(lat, 0, 10, 1), InvalidArgument);
  EXPECT_THROW(estimate_dispersion(lat, 17, 10, 1), InvalidArgument);
  EXPECT_THROW(estimate_dispersion(lat, 4, 0, 1), InvalidArgument);
}

TEST(Builder, ReportCountsEdgesPerMember) {
  const auto& r = tiny_build(DispersionKind::both_ways, true);
  ASSERT_EQ(r.report.members.size(), 3u);  // 4, 8, 16 (16 is also the whole lattice)
  for (const auto& m : r.report.members) {
    EXPECT_EQ(m.edges, r.lattice.num_edges(m.vertices));
    EXPECT_LE(m.without_out_edges, m.vertices);
    EXPECT_LE(m.without_in_edges, m.vertices);
  }
  EXPECT_EQ(r.report.edges, r.lattice.edges.size());
  EXPECT_GE(r.report.infeasible_pair_fraction, r.report.infeasible_pair_fraction_any_tile);
  EXPECT_EQ(r.report.pairs_checked, 16u * 15u);
  EXPECT_GT(r.report.selection_pruned, 0u);
}

TEST(Builder, QuadraticOrderAndThreeDimensions) {
  auto c2 = tiny_config(DispersionKind::both_ways, true, 2, 2);
  const auto l2 = build_lattice(c2);
  EXPECT_EQ(l2.vertices[0].order(), 2);
  EXPECT_EQ(l2.vertices.size(), 16u);
  EXPECT_TRUE(std::isfinite(l2.dispersion_list.back()));
  auto c3 = tiny_config(DispersionKind::both_ways, true, 3, 3);
  c3.params.samples = 60;
  c3.max_vertices = 6;
  c3.family = {3, 6};
  const auto l3 = build_lattice(c3);
  EXPECT_EQ(l3.vertices[0].dim(), 3);
  for (std::size_t k = 1; k < l3.dispersion_list.size(); ++k) EXPECT_LE(l3.dispersion_list[k], l3.dispersion_list[k - 1]);
  for (const auto& e : l3.edges) EXPECT_LE(e.cost, 2 * l3.dispersion_list[std::max(e.from, e.to)]);
}

TEST(Builder, RejectsAnInvalidConfig) {
  auto cfg = tiny_config();
  cfg.max_vertices = 500;
  EXPECT_THROW(build_lattice(cfg), FormatError);
  cfg = tiny_config();
  cfg.family = {8, 4};
  EXPECT_THROW(build_lattice(cfg), FormatError);
}

TEST(Builder, ProgressReportsEveryVertex) {
  auto cfg = tiny_config();
  cfg.params.samples = 40;
  cfg.max_vertices = 5;
  cfg.family = {5};
  std::vector<BuildStatus> seen;
  BuildProgress progress{[&](const BuildStatus& s) { seen.push_back(s); }};
  build_lattice(cfg, progress);
  std::size_t selection = 0;
  for (const auto& s : seen)
    if (s.phase == BuildStatus::Phase::selection) ++selection;
  EXPECT_EQ(selection, 5u);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().phase, BuildStatus::Phase::done);
}

}  // namespace
}  // namespace canopy

namespace canopy {
namespace {

TEST(CostBound, NeverAboveTheBvpCostAndOftenUseful) {
  for (const int order : {2, 3}) {
    SCOPED_TRACE(order);
    auto cfg = tiny_config(DispersionKind::both_ways, true, 2, order);
    const auto& p = cfg.params;
    const BvpSolver solver(p.dynamics, p.bvp_options());
    const CostBound bound(p);
    const auto samples = dense_samples(p, solver, 150, 11).states;
    int pruned = 0, checked = 0;
    for (std::size_t i = 0; i < samples.size(); ++i)
      for (std::size_t j = 0; j < samples.size(); j += 3) {
        if (i == j) continue;
        const auto r = solver.solve(samples[i], samples[j]);
        for (const double thr : {5.0, 20.0, 40.0, 80.0}) {
          ++checked;
          if (!bound.at_least(samples[i], samples[j], thr)) continue;
          ++pruned;
          if (r.ok()) {
            EXPECT_GE(r.cost, thr) << samples[i].to_string() << " -> " << samples[j].to_string();
          }
        }
        EXPECT_LE(bound.time_bound(samples[i], samples[j]), r.ok() ? r.cost : kInf);
      }
    EXPECT_GT(pruned, checked / 4);
  }
}

}  // namespace
}  // namespace canopy
