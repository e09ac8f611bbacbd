// The authors' JSON lattices: the reference files import with the right counts, a small
// hand-written file checks every conversion (tiles, powers, costs, limits), malformed input is
// rejected with a message naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "canopy/lattice/io.hpp"

namespace canopy {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

// Appended in place: GCC 12 at -O3 (with the tests' precompiled header) reports a false
// -Warray-bounds in the inlined operator+ of a temporary string.
std::string reference(const std::string& name) {
  std::string path = CANOPY_REFERENCE_DIR;
  path += '/';
  path += name;
  return path;
}

#define REQUIRE_REFERENCE(path)                                                              \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference file absent: " << (path)

TEST(AuthorsReference, ComplexTestImportsWithTheRightCounts) {
  const std::string path = reference("complex_test.json");
  REQUIRE_REFERENCE(path);
  AuthorsImportReport rep;
  const Lattice L = import_authors_lattice(path, &rep);
  EXPECT_EQ(rep.mp_type, "OptimizationMotionPrimitive");
  EXPECT_EQ(rep.vertices, 53u);
  EXPECT_EQ(rep.tiles, 9u);
  EXPECT_EQ(rep.rows, 900u);
  EXPECT_EQ(rep.entries, 900u * 53u);
  EXPECT_EQ(rep.entries_past_vertices, 0u);
  EXPECT_EQ(rep.self_loops, 53u);
  EXPECT_EQ(rep.edges + rep.self_loops + rep.empty_entries, rep.entries);
  EXPECT_EQ(rep.edges, 6628u);
  EXPECT_EQ(rep.edges_with_polynomials, rep.edges);
  EXPECT_EQ(rep.edges_without_polynomials, 0u);
  EXPECT_EQ(rep.state_mismatches, 0u) << "the tile mapping must explain every stored end state";
  EXPECT_DOUBLE_EQ(rep.tile_period, 3.02);
  EXPECT_TRUE(rep.searchable);
  // About half break the file's own limits (README); none matches rho*T^2 + J.
  EXPECT_GT(rep.edges_breaking_limits, rep.edges * 4 / 10);
  EXPECT_LT(rep.edges_breaking_limits, rep.edges * 6 / 10);
  EXPECT_GT(rep.worst_limit_ratio, 1.0);
  EXPECT_EQ(rep.costs_checked, rep.edges);
  EXPECT_GT(rep.costs_disagreeing, rep.edges / 2);
  EXPECT_EQ(rep.costs_matching_rho_T2, 0u);
  EXPECT_LT(rep.max_cost_relative_difference, 0.1) << "their costs are near rho*T + integral |a|^2";
  EXPECT_EQ(rep.dispersion_entries_infinite, 1u);  // the leading 0 placeholder

  EXPECT_EQ(L.params.dynamics.dim, 2);
  EXPECT_EQ(L.params.dynamics.order, 2);
  EXPECT_DOUBLE_EQ(L.params.dynamics.limits.vmax, 2.0);
  EXPECT_DOUBLE_EQ(L.params.dynamics.limits.amax, 10.0);
  EXPECT_DOUBLE_EQ(L.params.pmax, 1.51);
  EXPECT_DOUBLE_EQ(L.params.rho, 100.0);
  EXPECT_TRUE(L.params.tiled);
  EXPECT_EQ(L.params.samples, 100u);
  ASSERT_EQ(L.vertices.size(), 53u);
  EXPECT_TRUE(L.vertices[0] == State(2, 2));
  EXPECT_TRUE(std::isinf(L.dispersion_list[0]));
  EXPECT_DOUBLE_EQ(L.dispersion_list.back(), 100.88914362521966);
  ASSERT_EQ(L.segments.size(), L.edges.size());
  EXPECT_TRUE(L.unsearchable_reason.empty());

  // Every polynomial (converted to ascending powers) starts at its from-vertex and ends at its
  // to-vertex moved by 2 pmax * tile: this checks the tile mapping and the power order.
  for (std::size_t e = 0; e < L.edges.size(); ++e) {
    const auto& E = L.edges[e];
    const auto& S = L.segments[e];
    ASSERT_EQ(S.num_coeffs(), 5) << "quartics";
    EXPECT_DOUBLE_EQ(S.duration(), E.duration);
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(S.eval(a, 0, 0.0), L.vertices[E.from](0, a), 1e-8);
      EXPECT_NEAR(S.eval(a, 0, E.duration), L.vertices[E.to](0, a) + 3.02 * E.tile[static_cast<std::size_t>(a)], 1e-8);
    }
    EXPECT_EQ(E.tile[2], 0);
    EXPECT_GE(E.cost, L.params.rho * E.duration) << "canopy's cost rho*T + effort";
    EXPECT_LE(E.cost, L.params.edge_factor * L.dispersion_list.back());
    if (e > 0) {
      const auto& P = L.edges[e - 1];
      EXPECT_TRUE(std::tie(P.from, P.to, P.tile) < std::tie(E.from, E.to, E.tile)) << "sorted by (from, to, tile)";
    }
  }

  // The whole set is searchable, and the file round trip is exact.
  const auto g = L.graph(53);
  EXPECT_EQ(g->num_vertices(), 53u);
  EXPECT_EQ(g->num_edges(), L.edges.size());
  const std::string bytes = serialize_lattice(L);
  EXPECT_EQ(serialize_lattice(parse_lattice(bytes)), bytes);
  EXPECT_EQ(detect_lattice_format(path), LatticeFileFormat::authors_json);
  EXPECT_EQ(serialize_lattice(read_lattice(path)), bytes) << "read_lattice detects the JSON and imports it";
}

TEST(AuthorsReference, DroppingLimitViolationsKeepsTheRest) {
  const std::string path = reference("complex_test.json");
  REQUIRE_REFERENCE(path);
  AuthorsImportOptions opt;
  opt.drop_limit_violations = true;
  AuthorsImportReport rep;
  const Lattice L = import_authors_lattice(path, opt, &rep);
  EXPECT_EQ(rep.edges_dropped_for_limits, rep.edges_breaking_limits);
  EXPECT_EQ(L.edges.size() + rep.edges_dropped_for_limits, 6628u);
  for (const auto& s : L.segments) {
    EXPECT_LE(s.max_abs(1), 2.0 * (1 + 1e-6));
    EXPECT_LE(s.max_abs(2), 10.0 * (1 + 1e-6));
  }
}

TEST(AuthorsReference, LatticeTestIsInspectableButNotSearchable) {
  const std::string path = reference("lattice_test.json");
  REQUIRE_REFERENCE(path);
  AuthorsImportReport rep;
  const Lattice L = import_authors_lattice(path, &rep);
  EXPECT_EQ(rep.mp_type, "EuclideanMotionPrimitive");
  EXPECT_EQ(rep.vertices, 30u);
  EXPECT_EQ(rep.tiles, 1u);
  EXPECT_EQ(rep.rows, 30u);
  EXPECT_EQ(rep.self_loops, 30u);
  EXPECT_EQ(rep.edges, 870u);
  EXPECT_EQ(rep.edges_without_polynomials, 870u);
  EXPECT_EQ(rep.edges_without_duration, 900u);
  EXPECT_EQ(rep.costs_matching_euclidean, 870u) << "cost = |end_state - start_state|";
  EXPECT_EQ(rep.state_mismatches, 0u);
  EXPECT_FALSE(rep.searchable);
  EXPECT_EQ(L.params.dynamics.order, 3);
  EXPECT_FALSE(L.params.tiled);
  EXPECT_DOUBLE_EQ(L.params.pmax, 10.0);
  EXPECT_DOUBLE_EQ(L.params.dynamics.limits.vmax, 5.0);
  EXPECT_DOUBLE_EQ(L.params.dynamics.limits.amax, 3.0);
  EXPECT_TRUE(std::isinf(L.params.dynamics.limits.jmax));
  EXPECT_EQ(L.vertices.size(), 30u);
  EXPECT_EQ(L.edges.size(), 870u);
  EXPECT_TRUE(L.segments.empty());
  EXPECT_DOUBLE_EQ(L.dispersion_list.front(), 15.08818479183298);
  EXPECT_THAT(L.unsearchable_reason, HasSubstr("costs only"));
  try {
    L.graph(30);
    ADD_FAILURE() << "a cost-only lattice must not turn into a searchable graph";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot be searched"));
  }
  // The mark survives the canopy file.
  const Lattice back = parse_lattice(serialize_lattice(L));
  EXPECT_EQ(back.unsearchable_reason, L.unsearchable_reason);
  EXPECT_THROW(back.graph(30), InvalidArgument);
}

// ---- a small hand-written file in the authors' format ----

/// d = 2, q = 2, tiled, pmax 3 (period 6), vmax 5, amax 3, rho 10, two vertices, a table of
/// 3 requested vertices x 9 tiles = 27 rows x 2 columns.
json small_file() {
  json j;
  j["mp_type"] = "OptimizationMotionPrimitive";
  j["num_dims"] = 2;
  j["control_space_q"] = 2;
  j["tiling"] = true;
  j["rho"] = 10;
  j["max_state"] = {3.0, 5.0, 3.0, 100.0};
  j["num_dense_samples"] = 40;
  j["check_backwards_dispersion"] = true;
  j["vertices"] = {{0.0, 0.0, 0.0, 0.0}, {-2.0, 0.0, 4.0, 0.0}};
  j["dispersion_list"] = {0, 50.0};
  j["dispersion"] = 50.0;
  json edges = json::array();
  for (int i = 0; i < 27 * 2; ++i) edges.push_back(json::object());
  const double T3 = 3.0;
  // idx 0: row 0 (vertex 0, tile 0), col 0: a self loop.
  edges[0] = {{"cost", 2.5}, {"traj_time", 0.25}, {"start_state", {0, 0, 0, 0}}, {"end_state", {0, 0, 0, 0}},
              {"polys", {{0.0, 0.0}, {0.0}}}};
  // idx 30: row 15 = vertex 1 x 9 + tile 6 (digits x 2, y 0: +1, 0), col 0. x(t) = t^2 over
  // T = 2: ends at x = 4 = -2 + 6, v = 4. Effort: a = 2, integral 8; ours 10*2 + 8 = 28.
  // Stored as rho*T^2 + J = 48 (the other convention).
  edges[30] = {{"cost", 48.0}, {"traj_time", 2.0}, {"start_state", {0, 0, 0, 0}}, {"end_state", {4.0, 0, 4.0, 0}},
               {"polys", {{1.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}}};
  // idx 4: row 2 = vertex 0 x 9 + tile 2 (digits x 0, y 2: 0, +1), col 0. Rest to rest over 6 m
  // in y in T = 3: y = 2 t^2 - (12/27) t^3, peak acceleration 4 > amax 3; effort 16, ours 46.
  edges[4] = {{"cost", 46.0}, {"traj_time", T3}, {"start_state", {0, 0, 0, 0}}, {"end_state", {0, 6.0, 0, 0}},
              {"polys", {{0.0}, {-12.0 / 27.0, 2.0, 0.0, 0.0}}}};
  // idx 41: row 20 (vertex 2: past the stored vertices): dropped.
  edges[41] = {{"cost", 1.0}, {"traj_time", 1.0}, {"start_state", {0, 0, 0, 0}}, {"end_state", {0, 0, 0, 0}}};
  j["edges"] = edges;
  return j;
}

Lattice import_text(const json& j, AuthorsImportReport* rep = nullptr, const AuthorsImportOptions& opt = {}) {
  return import_authors_lattice_text(j.dump(), "small.json", opt, rep);
}

TEST(AuthorsSmall, ConversionOfTilesPowersCostsAndLimits) {
  AuthorsImportReport rep;
  const Lattice L = import_text(small_file(), &rep);
  EXPECT_EQ(rep.vertices, 2u);
  EXPECT_EQ(rep.rows, 27u);
  EXPECT_EQ(rep.self_loops, 1u);
  EXPECT_EQ(rep.entries_past_vertices, 1u);
  EXPECT_EQ(rep.empty_entries, 54u - 4u);
  EXPECT_EQ(rep.edges, 2u);
  EXPECT_EQ(rep.state_mismatches, 0u);
  EXPECT_EQ(rep.polynomial_endpoint_mismatches, 0u);
  EXPECT_EQ(rep.edges_breaking_limits, 1u);
  EXPECT_EQ(rep.edges_breaking_amax, 1u);
  EXPECT_EQ(rep.edges_breaking_vmax, 0u);
  EXPECT_NEAR(rep.worst_limit_ratio, 4.0 / 3.0, 1e-9);
  EXPECT_EQ(rep.costs_checked, 2u);
  EXPECT_EQ(rep.costs_matching_rho_T, 1u);
  EXPECT_EQ(rep.costs_matching_rho_T2, 1u);
  EXPECT_EQ(rep.costs_disagreeing, 1u);
  EXPECT_NEAR(rep.max_cost_relative_difference, 20.0 / 28.0, 1e-9);
  EXPECT_TRUE(std::isinf(L.params.dynamics.limits.jmax)) << "max_state[3] is no limit for q = 2";
  ASSERT_EQ(L.edges.size(), 2u);
  // Sorted by (from, to, tile): 0 -> 0 in tile (0, +1), then 0 -> 1 in tile (+1, 0).
  EXPECT_EQ(L.edges[0].to, 0u);
  EXPECT_EQ(L.edges[0].tile, (TileOffset{0, 1, 0}));
  EXPECT_NEAR(L.edges[0].cost, 46.0, 1e-9);
  EXPECT_EQ(L.edges[1].to, 1u);
  EXPECT_EQ(L.edges[1].tile, (TileOffset{1, 0, 0}));
  EXPECT_NEAR(L.edges[1].cost, 28.0, 1e-9) << "canopy's cost recomputed from the polynomial";
  EXPECT_DOUBLE_EQ(L.edges[1].duration, 2.0);
  ASSERT_EQ(L.segments.size(), 2u);
  EXPECT_DOUBLE_EQ(L.segments[1].coeff(0, 2), 1.0) << "ascending powers";
  EXPECT_DOUBLE_EQ(L.segments[1].coeff(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(L.segments[0].coeff(1, 3), -12.0 / 27.0);
  EXPECT_EQ(L.segments[0].num_coeffs(), 4);
  EXPECT_TRUE(std::isinf(L.dispersion_list[0]));
  EXPECT_DOUBLE_EQ(L.dispersion_list[1], 50.0);
  EXPECT_DOUBLE_EQ(L.params.edge_factor, 2.0);
  EXPECT_EQ(L.family, (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(L.params.dispersion, DispersionKind::both_ways);

  AuthorsImportOptions drop;
  drop.drop_limit_violations = true;
  const Lattice D = import_text(small_file(), &rep, drop);
  ASSERT_EQ(D.edges.size(), 1u);
  EXPECT_EQ(D.edges[0].to, 1u);
  EXPECT_EQ(rep.edges_dropped_for_limits, 1u);
}

TEST(AuthorsSmall, WrongTileOrStartIsReportedNotHidden) {
  json j = small_file();
  j["edges"][30]["end_state"] = {-2.0 - 6.0, 0, 4.0, 0};  // as if tile 6 meant -1 in x
  AuthorsImportReport rep;
  import_text(j, &rep);
  EXPECT_EQ(rep.state_mismatches, 1u);
  EXPECT_EQ(rep.polynomial_endpoint_mismatches, 1u);
}

TEST(AuthorsSmall, ThreeDimensionalTileIndices) {
  // d = 3: 27 tiles, index = 9 x digit(x) + 3 x digit(y) + digit(z); 1 -> -1, 2 -> +1.
  json j = small_file();
  j["num_dims"] = 3;
  j["vertices"] = {{0, 0, 0, 0, 0, 0}};
  j["dispersion_list"] = {50.0};
  json edges = json::array();
  for (int i = 0; i < 27; ++i) edges.push_back(json::object());
  // tile index 9 * 2 + 3 * 1 + 0 = 21 -> (+1, -1, 0): end position (6, -6, 0).
  edges[21] = {{"cost", 1.0}, {"traj_time", 1.0}, {"start_state", {0, 0, 0, 0, 0, 0}}, {"end_state", {6.0, -6.0, 0, 0, 0, 0}}};
  j["edges"] = edges;
  AuthorsImportReport rep;
  const Lattice L = import_text(j, &rep);
  EXPECT_EQ(rep.tiles, 27u);
  EXPECT_EQ(rep.state_mismatches, 0u);
  ASSERT_EQ(L.edges.size(), 1u);
  EXPECT_EQ(L.edges[0].tile, (TileOffset{1, -1, 0}));
  EXPECT_FALSE(rep.searchable);
}

std::string import_error(const json& j) {
  try {
    import_text(j);
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "small.json");
    return e.what();
  }
  ADD_FAILURE() << "accepted malformed input";
  return "";
}

TEST(AuthorsSmall, MalformedInputNamesTheField) {
  auto with = [](auto&& edit) {
    json j = small_file();
    edit(j);
    return import_error(j);
  };
  EXPECT_THAT(with([](json& j) { j.erase("vertices"); }), HasSubstr("vertices: missing"));
  EXPECT_THAT(with([](json& j) { j["num_dims"] = 4; }), HasSubstr("num_dims: 4"));
  EXPECT_THAT(with([](json& j) { j["control_space_q"] = "two"; }), HasSubstr("control_space_q: not an integer"));
  EXPECT_THAT(with([](json& j) { j["tiling"] = 1; }), HasSubstr("tiling: not a boolean"));
  EXPECT_THAT(with([](json& j) { j["rho"] = -1; }), HasSubstr("rho: -1 must be positive"));
  EXPECT_THAT(with([](json& j) { j["max_state"] = {3.0}; }), HasSubstr("max_state"));
  EXPECT_THAT(with([](json& j) { j["vertices"][1] = {1.0, 2.0, 3.0}; }), HasSubstr("vertices[1]: has 3 numbers, expected 4"));
  EXPECT_THAT(with([](json& j) { j["vertices"][1][2] = 9.0; }), HasSubstr("vertices[1]: velocity 9"));
  EXPECT_THAT(with([](json& j) { j["vertices"][1][0] = 3.5; }), HasSubstr("vertices[1]: position 3.5"));
  EXPECT_THAT(with([](json& j) { j["vertices"][1][1] = "x"; }), HasSubstr("vertices[1][1]: not a number"));
  EXPECT_THAT(with([](json& j) { j["dispersion_list"] = {50.0}; }), HasSubstr("dispersion_list: has 1 entries for 2 vertices"));
  EXPECT_THAT(with([](json& j) { j["dispersion_list"][1] = -3; }), HasSubstr("dispersion_list[1]: -3 is negative"));
  EXPECT_THAT(with([](json& j) { j["edges"].erase(0); }), HasSubstr("edges: 53 entries is not a multiple"));
  EXPECT_THAT(with([](json& j) { j["edges"] = json::array({json::object(), json::object()}); }), HasSubstr("edges: 1 rows"));
  EXPECT_THAT(with([](json& j) { j["edges"][30]["cost"] = "cheap"; }), HasSubstr("edges[30].cost: not a number"));
  EXPECT_THAT(with([](json& j) { j["edges"][30].erase("start_state"); }), HasSubstr("edges[30].start_state: missing"));
  EXPECT_THAT(with([](json& j) { j["edges"][30]["end_state"] = {1, 2}; }), HasSubstr("edges[30].end_state: has 2 numbers"));
  EXPECT_THAT(with([](json& j) { j["edges"][30]["traj_time"] = nullptr; }), HasSubstr("edges[30].traj_time: null, but the edge has polynomials"));
  EXPECT_THAT(with([](json& j) { j["edges"][30]["polys"] = {{1.0}}; }), HasSubstr("edges[30].polys: expected 2 polynomials"));
  EXPECT_THAT(with([](json& j) { j["edges"][30]["polys"][1] = std::vector<double>(9, 1.0); }),
              HasSubstr("edges[30].polys[1]: degree 8 is above 7"));
  EXPECT_THAT(with([](json& j) { j["edges"][30] = 5; }), HasSubstr("edges[30]: not an object"));
}

TEST(AuthorsSmall, NotJsonOrNotAnObject) {
  for (const char* text : {"{\"vertices\": [", "[1, 2, 3]", "", "{} trailing"}) {
    try {
      import_authors_lattice_text(text, "bad.json");
      ADD_FAILURE() << text;
    } catch (const FormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.json"));
    }
  }
  EXPECT_THROW(import_authors_lattice("/nonexistent/lattice.json"), FormatError);
}

TEST(AuthorsSmall, LeadingZeroCoefficientsDoNotRaiseTheDegree) {
  json j = small_file();
  std::vector<double> c(12, 0.0);  // 11 leading zeros then the constant: degree 0
  j["edges"][4]["polys"][0] = c;
  AuthorsImportReport rep;
  const Lattice L = import_text(j, &rep);
  EXPECT_EQ(L.segments[0].num_coeffs(), 4);
}

}  // namespace
}  // namespace canopy
