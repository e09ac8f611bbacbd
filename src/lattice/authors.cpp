// The authors' JSON lattices (docs/formats.md, "Authors' JSON lattices (import)").
//
// Layout (from ljarin/dispersion_motion_planning, checked against the reference files):
// num_dims d, control_space_q q, tiling, rho, max_state = [pmax, vmax, amax, (jmax)],
// vertices = flat [p..., v..., (a...)] lists in greedy order, dispersion_list (entry i: after
// i + 1 vertices; a leading 0 is a placeholder), edges = flat R x N table, entry
// [row * N + col] the primitive from vertex col to vertex row / T in tile row % T (T = 3^d
// tiles when tiled, else 1). Tile index digits (base 3, first axis most significant) map
// 0 -> 0, 1 -> -1, 2 -> +1 tile periods, the period being 2 * max_state[0].
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "canopy/lattice/io.hpp"

namespace canopy {

namespace {

using nlohmann::json;

struct Ctx {
  const std::string& name;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const { throw FormatError(name, field, problem); }
  const json& req(const json& obj, const std::string& key, const std::string& prefix = "") const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(prefix + key, "missing");
    return *it;
  }
  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, fmt::format("not a number ({})", v.type_name()));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "not finite");
    return x;
  }
  double positive(const json& v, const std::string& field) const {
    const double x = number(v, field);
    if (!(x > 0)) fail(field, fmt::format("{} must be positive", x));
    return x;
  }
  std::int64_t integer(const json& v, const std::string& field) const {
    if (!v.is_number_integer()) fail(field, fmt::format("not an integer ({})", v.type_name()));
    return v.get<std::int64_t>();
  }
  std::vector<double> numbers(const json& v, const std::string& field, std::size_t n) const {
    if (!v.is_array()) fail(field, fmt::format("not an array ({})", v.type_name()));
    if (n != 0 && v.size() != n) fail(field, fmt::format("has {} numbers, expected {}", v.size(), n));
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const json& x = v[i];
      if (x.is_number()) {
        const double d = x.get<double>();
        if (std::isfinite(d)) {
          out.push_back(d);
          continue;
        }
      }
      number(x, fmt::format("{}[{}]", field, i));  // throws with the field named
    }
    return out;
  }
};

State state_from_flat(const std::vector<double>& x, int d, int q) {
  State s(d, q);
  for (int k = 0; k < q; ++k)
    for (int a = 0; a < d; ++a) s(k, a) = x[static_cast<std::size_t>(k * d + a)];
  return s;
}

/// Tile index of the authors' table -> canopy tile offset (see the file comment).
TileOffset tile_of_index(std::size_t index, int d) {
  TileOffset t{0, 0, 0};
  for (int a = d - 1; a >= 0; --a) {
    const auto digit = index % 3;
    index /= 3;
    t[static_cast<std::size_t>(a)] = static_cast<std::int8_t>(digit == 0 ? 0 : digit == 1 ? -1 : 1);
  }
  return t;
}

/// integral_0^T (d^m/dt^m p(t))^2 dt summed over axes.
double effort_of(const PolySegment& s, int m) {
  const double T = s.duration();
  double total = 0;
  for (int a = 0; a < s.dim(); ++a) {
    std::vector<double> c;
    for (int k = m; k < s.num_coeffs(); ++k) {
      double f = 1;
      for (int i = 0; i < m; ++i) f *= static_cast<double>(k - i);
      c.push_back(f * s.coeff(a, k));
    }
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t j = 0; j < c.size(); ++j) {
        const auto p = static_cast<double>(i + j + 1);
        total += c[i] * c[j] * std::pow(T, p) / p;
      }
  }
  return total;
}

bool close(double a, double b, double tol) { return std::abs(a - b) <= tol * std::max(1.0, std::abs(b)); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Lattice import_authors_lattice_text(const std::string& text, const std::string& name, const AuthorsImportOptions& opt,
                                    AuthorsImportReport* out_report) {
  const Ctx cx{name};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
    cx.fail("", fmt::format("malformed JSON: {}", e.what()));
  }
  if (!j.is_object()) cx.fail("", "not a JSON object (the authors' lattice is an object of fields)");

  AuthorsImportReport rep;
  rep.file = name;
  const double tol = opt.tolerance;
  auto note = [&](std::string s) { rep.notes.push_back(std::move(s)); };

  // ---- parameters ----
  const json& mp = cx.req(j, "mp_type");
  if (!mp.is_string()) cx.fail("mp_type", "not a string");
  rep.mp_type = mp.get<std::string>();
  const auto d64 = cx.integer(cx.req(j, "num_dims"), "num_dims");
  if (d64 != 2 && d64 != 3) cx.fail("num_dims", fmt::format("{} (2 or 3 supported)", d64));
  const auto q64 = cx.integer(cx.req(j, "control_space_q"), "control_space_q");
  if (q64 != 2 && q64 != 3) cx.fail("control_space_q", fmt::format("{} (2 or 3 supported)", q64));
  const int d = static_cast<int>(d64), q = static_cast<int>(q64);
  rep.dim = d;
  rep.order = q;
  const json& tiling = cx.req(j, "tiling");
  if (!tiling.is_boolean()) cx.fail("tiling", "not a boolean");
  rep.tiled = tiling.get<bool>();
  rep.rho = cx.positive(cx.req(j, "rho"), "rho");
  rep.max_state = cx.numbers(cx.req(j, "max_state"), "max_state", 0);
  if (rep.max_state.size() < static_cast<std::size_t>(q))
    cx.fail("max_state", fmt::format("has {} entries, q = {} needs [pmax, vmax{}]", rep.max_state.size(), q, q == 3 ? ", amax" : ""));
  for (std::size_t i = 0; i < rep.max_state.size(); ++i)
    if (!(rep.max_state[i] > 0)) cx.fail(fmt::format("max_state[{}]", i), "must be positive");
  if (j.contains("num_dense_samples")) {
    const auto n = cx.integer(j["num_dense_samples"], "num_dense_samples");
    if (n < 0) cx.fail("num_dense_samples", "negative");
    rep.num_dense_samples = static_cast<std::size_t>(n);
  }
  DispersionKind kind = DispersionKind::both_ways;
  if (j.contains("check_backwards_dispersion")) {
    if (!j["check_backwards_dispersion"].is_boolean()) cx.fail("check_backwards_dispersion", "not a boolean");
    kind = j["check_backwards_dispersion"].get<bool>() ? DispersionKind::both_ways : DispersionKind::to_graph;
  }

  Lattice L;
  auto& P = L.params;
  P.dynamics.dim = d;
  P.dynamics.order = q;
  P.pmax = rep.max_state[0];
  P.dynamics.limits.vmax = rep.max_state[1];
  P.dynamics.limits.amax = rep.max_state.size() > 2 ? rep.max_state[2] : kInf;
  P.dynamics.limits.jmax = (q == 3 && rep.max_state.size() > 3) ? rep.max_state[3] : kInf;
  if (q == 2 && rep.max_state.size() > 3)
    note(fmt::format("max_state[3] = {} (jerk) is no limit of a q = 2 system (acceleration input); not imposed", rep.max_state[3]));
  if (q == 2 && rep.max_state.size() < 3) note("no acceleration limit (max_state has 2 entries): acceleration unbounded");
  P.rho = rep.rho;
  P.tiled = rep.tiled;
  P.dispersion = kind;
  P.samples = rep.num_dense_samples;
  P.seed = 0;
  P.software_version = "dispersion_motion_planning (authors' Python)";
  L.origin = fmt::format("authors JSON {} ({})", std::filesystem::path(name).filename().string(), rep.mp_type);
  rep.tiles = rep.tiled ? (d == 2 ? 9 : 27) : 1;
  rep.tile_period = rep.tiled ? 2.0 * P.pmax : 0.0;

  // ---- vertices ----
  const json& jv = cx.req(j, "vertices");
  if (!jv.is_array()) cx.fail("vertices", "not an array");
  if (jv.empty()) cx.fail("vertices", "empty");
  const std::size_t N = jv.size();
  rep.vertices = N;
  const auto width = static_cast<std::size_t>(d * q);
  for (std::size_t i = 0; i < N; ++i) {
    const std::string f = fmt::format("vertices[{}]", i);
    const State s = state_from_flat(cx.numbers(jv[i], f, width), d, q);
    const std::string why = P.dynamics.why_not(s, tol * 10);
    if (!why.empty()) cx.fail(f, why + " (the file's own max_state)");
    for (int a = 0; a < d; ++a)
      if (std::abs(s(0, a)) > P.pmax * (1 + tol))
        cx.fail(f, fmt::format("position {} on axis {} is outside [-max_state[0], max_state[0]] = [-{}, {}]", s(0, a), a, P.pmax, P.pmax));
    L.vertices.push_back(s);
  }
  if (!(L.vertices[0] == State(d, q))) note("vertex 0 is not the zero state");

  // ---- dispersion list ----
  const json& jd = cx.req(j, "dispersion_list");
  if (!jd.is_array()) cx.fail("dispersion_list", "not an array");
  if (jd.size() != N) cx.fail("dispersion_list", fmt::format("has {} entries for {} vertices", jd.size(), N));
  for (std::size_t i = 0; i < N; ++i) {
    const std::string f = fmt::format("dispersion_list[{}]", i);
    double v = jd[i].is_null() ? kInf : cx.number(jd[i], f);
    if (v < 0) cx.fail(f, fmt::format("{} is negative", v));
    if (v == 0 && N > 1) {
      v = kInf;  // a finite vertex set of a continuous space cannot have dispersion 0: a placeholder
      ++rep.dispersion_entries_infinite;
    } else if (v == kInf) {
      ++rep.dispersion_entries_infinite;
    }
    L.dispersion_list.push_back(v);
  }
  if (rep.dispersion_entries_infinite > 0)
    note(fmt::format("{} dispersion_list entr{} 0 or null (placeholders): read as unknown (+inf), not family members",
                     rep.dispersion_entries_infinite, rep.dispersion_entries_infinite == 1 ? "y is" : "ies are"));
  for (std::size_t i = 1; i < N; ++i)
    if (std::isfinite(L.dispersion_list[i - 1]) && L.dispersion_list[i] > L.dispersion_list[i - 1] * (1 + tol)) {
      note(fmt::format("dispersion_list increases at entry {}", i));
      break;
    }
  if (j.contains("dispersion")) {
    const double disp = cx.number(j["dispersion"], "dispersion");
    if (!close(disp, L.dispersion_list.back(), tol))
      note(fmt::format("dispersion {} differs from the last dispersion_list entry {}", disp, L.dispersion_list.back()));
  }

  // ---- edges ----
  const json& je = cx.req(j, "edges");
  if (!je.is_array()) cx.fail("edges", "not an array");
  if (je.size() % N != 0) cx.fail("edges", fmt::format("{} entries is not a multiple of the {} vertices (rows x columns)", je.size(), N));
  rep.entries = je.size();
  rep.rows = je.size() / N;
  if (rep.rows % rep.tiles != 0)
    cx.fail("edges", fmt::format("{} rows is not a multiple of the {} tiles (row = end vertex x tiles + tile)", rep.rows, rep.tiles));
  if (rep.rows < N * rep.tiles)
    cx.fail("edges", fmt::format("{} rows for {} vertices x {} tiles", rep.rows, N, rep.tiles));
  rep.max_endpoint_error.assign(static_cast<std::size_t>(q), 0.0);

  struct Imported {
    StoredEdge e;
    PolySegment s;
    bool has_poly;
  };
  std::vector<Imported> imported;
  double max_duration = 0, sum_rel = 0;
  for (std::size_t idx = 0; idx < je.size(); ++idx) {
    const json& x = je[idx];
    const std::string f = fmt::format("edges[{}]", idx);
    if (x.is_null() || (x.is_object() && x.empty())) {
      ++rep.empty_entries;
      continue;
    }
    if (!x.is_object()) cx.fail(f, fmt::format("not an object ({})", x.type_name()));
    const std::size_t row = idx / N, col = idx % N, end = row / rep.tiles, tile_index = row % rep.tiles;
    if (end >= N) {
      ++rep.entries_past_vertices;
      continue;
    }
    const double cost = cx.number(cx.req(x, "cost", f + "."), f + ".cost");
    if (cost < 0) cx.fail(f + ".cost", fmt::format("{} is negative", cost));
    const State start = state_from_flat(cx.numbers(cx.req(x, "start_state", f + "."), f + ".start_state", width), d, q);
    const State stop = state_from_flat(cx.numbers(cx.req(x, "end_state", f + "."), f + ".end_state", width), d, q);
    const TileOffset tile = tile_of_index(tile_index, d);
    VecX shift = VecX::Zero(d);
    for (int a = 0; a < d; ++a) shift[a] = rep.tile_period * tile[static_cast<std::size_t>(a)];
    const State expected_end = L.vertices[end].translated(shift);
    const double stol = 1e-9 * (1 + rep.tile_period);
    if (start.max_abs_diff(L.vertices[col]) > stol || stop.max_abs_diff(expected_end) > stol) ++rep.state_mismatches;

    double T = 0;
    const json& jt = cx.req(x, "traj_time", f + ".");
    const bool has_T = !jt.is_null();
    if (has_T) {
      T = cx.number(jt, f + ".traj_time");
      if (T < 0) cx.fail(f + ".traj_time", fmt::format("{} is negative", T));
    } else {
      ++rep.edges_without_duration;
    }
    const bool self_loop = end == col && tile_index == 0;

    Imported im{StoredEdge{static_cast<std::uint32_t>(col), static_cast<std::uint32_t>(end), tile, cost, T}, PolySegment(d, 1, T),
                false};
    auto jp = x.find("polys");
    if (jp != x.end() && !jp->is_null()) {
      const std::string fp = f + ".polys";
      if (!jp->is_array() || jp->size() != static_cast<std::size_t>(d))
        cx.fail(fp, fmt::format("expected {} polynomials (one per axis)", d));
      if (!has_T) cx.fail(f + ".traj_time", "null, but the edge has polynomials");
      if (!(T > 0)) cx.fail(f + ".traj_time", "must be positive for a polynomial edge");
      std::vector<std::vector<double>> rows;
      std::size_t nc = 1;
      for (int a = 0; a < d; ++a) {
        auto c = cx.numbers((*jp)[static_cast<std::size_t>(a)], fmt::format("{}[{}]", fp, a), 0);
        std::size_t lead = 0;  // exact leading zeros do not raise the degree
        while (lead + 1 < c.size() && c[lead] == 0.0) ++lead;
        c.erase(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(lead));
        if (c.empty()) cx.fail(fmt::format("{}[{}]", fp, a), "empty polynomial");
        if (c.size() > static_cast<std::size_t>(kMaxCoeffs))
          cx.fail(fmt::format("{}[{}]", fp, a),
                  fmt::format("degree {} is above {}, the most a PolySegment holds ({} coefficients per axis)", c.size() - 1,
                              kMaxCoeffs - 1, kMaxCoeffs));
        nc = std::max(nc, c.size());
        rows.push_back(std::move(c));
      }
      PolySegment s(d, static_cast<int>(nc), T);
      for (int a = 0; a < d; ++a) {
        const auto& c = rows[static_cast<std::size_t>(a)];
        for (std::size_t k = 0; k < c.size(); ++k) s.coeff(a, static_cast<int>(k)) = c[c.size() - 1 - k];  // highest power first
      }
      im.s = s;
      im.has_poly = true;
    }
    if (self_loop) {
      ++rep.self_loops;
      continue;
    }
    if (im.has_poly) {
      ++rep.edges_with_polynomials;
      const PolySegment& s = im.s;
      // Endpoints against the stored states.
      bool endpoint_bad = false;
      for (int k = 0; k < q; ++k)
        for (int a = 0; a < d; ++a) {
          const double e0 = std::abs(s.eval(a, k, 0.0) - start(k, a)), e1 = std::abs(s.eval(a, k, T) - stop(k, a));
          auto& m = rep.max_endpoint_error[static_cast<std::size_t>(k)];
          m = std::max({m, e0, e1});
          if (e0 > 1e-6 * (1 + std::abs(start(k, a))) || e1 > 1e-6 * (1 + std::abs(stop(k, a)))) endpoint_bad = true;
        }
      if (endpoint_bad) ++rep.polynomial_endpoint_mismatches;
      // Limits.
      bool breaks = false;
      const int top = q == 3 ? 3 : 2;
      for (int k = 1; k <= top; ++k) {
        const double bound = P.dynamics.limits.of(k);
        if (!std::isfinite(bound)) continue;
        const double m = s.max_abs(k);
        rep.worst_limit_ratio = std::max(rep.worst_limit_ratio, m / bound);
        if (m > bound * (1 + tol)) {
          breaks = true;
          ++(k == 1 ? rep.edges_breaking_vmax : k == 2 ? rep.edges_breaking_amax : rep.edges_breaking_jmax);
        }
      }
      if (breaks) ++rep.edges_breaking_limits;
      // Costs: ours is rho*T + integral |u|^2 with u the q-th derivative of position.
      const double effort = effort_of(s, q);
      const double ours = P.rho * T + effort;
      if (!std::isfinite(ours))  // e.g. huge coefficients: a NaN cost would never satisfy the edge-factor loop below
        cx.fail(f + ".polys", fmt::format("the cost rho*T + integral |u|^2 of this polynomial is not finite ({})", ours));
      ++rep.costs_checked;
      const double rel = std::abs(cost - ours) / std::max(ours, 1e-300);
      sum_rel += rel;
      rep.max_cost_relative_difference = std::max(rep.max_cost_relative_difference, rel);
      if (rel > tol) ++rep.costs_disagreeing;
      if (close(cost, ours, tol)) ++rep.costs_matching_rho_T;
      if (close(cost, P.rho * T * T + effort, tol)) ++rep.costs_matching_rho_T2;
      if (close(cost, P.rho * T, tol)) ++rep.costs_matching_time_only;
      im.e.cost = ours;
      if (breaks && opt.drop_limit_violations) {
        ++rep.edges_dropped_for_limits;
        continue;
      }
    } else {
      ++rep.edges_without_polynomials;
      const double euclid = std::sqrt((start.raw() - stop.raw()).squaredNorm());
      if (close(cost, euclid, tol)) ++rep.costs_matching_euclidean;
      if (has_T && close(cost, P.rho * T, tol)) ++rep.costs_matching_time_only;
    }
    max_duration = std::max(max_duration, T);
    imported.push_back(std::move(im));
  }
  if (rep.costs_checked > 0) rep.mean_cost_relative_difference = sum_rel / static_cast<double>(rep.costs_checked);
  P.max_duration = std::max(P.max_duration, max_duration);

  // Mixed files: keep the searchable part.
  if (rep.edges_with_polynomials > 0 && rep.edges_without_polynomials > 0) {
    note(fmt::format("{} edges without polynomials dropped (the other {} have them)", rep.edges_without_polynomials,
                     rep.edges_with_polynomials));
    std::erase_if(imported, [](const Imported& im) { return !im.has_poly; });
  }
  rep.searchable = rep.edges_with_polynomials > 0 && !imported.empty();
  if (!rep.searchable)
    L.unsearchable_reason = fmt::format(
        "imported from the authors' {} lattice {}: its edges carry costs only, no polynomials (they cannot be flown or "
        "collision-checked), so it can be inspected but not searched",
        rep.mp_type, std::filesystem::path(name).filename().string());

  // Sorted by (from, to, tile), polynomials in parallel.
  std::sort(imported.begin(), imported.end(), [](const Imported& a, const Imported& b) {
    return std::tie(a.e.from, a.e.to, a.e.tile) < std::tie(b.e.from, b.e.to, b.e.tile);
  });
  for (auto& im : imported) {
    L.edges.push_back(im.e);
    if (rep.searchable) L.segments.push_back(std::move(im.s));
  }
  rep.edges = L.edges.size();

  // Edge factor: every imported edge belongs to the full set (cost <= factor * its dispersion).
  double factor = 2.0;
  const double dN = L.dispersion_list.back();
  if (std::isfinite(dN) && dN > 0)
    for (const auto& e : L.edges) factor = std::max(factor, e.cost / dN);
  while (std::isfinite(dN)) {  // make cost <= factor * dN hold in floating point too
    bool ok = true;
    for (const auto& e : L.edges) ok = ok && e.cost <= factor * dN;
    if (ok) break;
    factor = std::nextafter(factor, kInf);
  }
  P.edge_factor = factor;
  rep.edge_factor = factor;
  // The authors fly the whole set: it is the one family member (when its dispersion is known).
  if (std::isfinite(dN)) L.family = {static_cast<std::uint32_t>(N)};
  if (factor > 2.0)
    note(fmt::format("edge_factor {:.6g} (> 2) so that the full set keeps every imported edge{}", factor,
                     rep.searchable ? " at canopy's recomputed cost" : ""));
  if (rep.edges_breaking_limits > 0)
    note(fmt::format("{} of {} polynomial edges break the file's own limits (worst: {:.4g} x the bound){}", rep.edges_breaking_limits,
                     rep.edges_with_polynomials, rep.worst_limit_ratio, opt.drop_limit_violations ? "; dropped" : "; kept"));
  if (rep.costs_disagreeing > 0)
    note(fmt::format("{} of {} stored costs differ from rho*T + integral |u|^2 of their polynomial (max {:.3g}%, mean {:.3g}%); "
                     "canopy's recomputed cost is used",
                     rep.costs_disagreeing, rep.costs_checked, 100 * rep.max_cost_relative_difference,
                     100 * rep.mean_cost_relative_difference));
  if (rep.polynomial_endpoint_mismatches > 0)
    note(fmt::format("{} polynomials do not join their stored start and end states (max error per derivative: {})",
                     rep.polynomial_endpoint_mismatches, fmt::join(rep.max_endpoint_error, ", ")));
  if (rep.state_mismatches > 0)
    note(fmt::format("{} edges' start/end states differ from the vertices their table position names", rep.state_mismatches));
  if (rep.costs_matching_euclidean > 0)
    note(fmt::format("{} cost-only edges cost the Euclidean distance between the stored states (not canopy's cost units)",
                     rep.costs_matching_euclidean));
  if (rep.entries_past_vertices > 0) note(fmt::format("{} non-empty entries in rows past the stored vertices dropped", rep.entries_past_vertices));

  if (out_report) *out_report = std::move(rep);
  return L;
}

Lattice import_authors_lattice(const std::string& path, const AuthorsImportOptions& options, AuthorsImportReport* report) {
  return import_authors_lattice_text(read_text(path), path, options, report);
}

Lattice import_authors_lattice(const std::string& path, AuthorsImportReport* report) {
  return import_authors_lattice(path, AuthorsImportOptions{}, report);
}

std::string authors_report_json(const AuthorsImportReport& r) {
  json j;
  j["file"] = r.file;
  j["mp_type"] = r.mp_type;
  j["dim"] = r.dim;
  j["order"] = r.order;
  j["tiled"] = r.tiled;
  j["rho"] = r.rho;
  j["max_state"] = r.max_state;
  j["num_dense_samples"] = r.num_dense_samples;
  j["vertices"] = r.vertices;
  j["tiles"] = r.tiles;
  j["tile_period"] = r.tile_period;
  j["rows"] = r.rows;
  j["entries"] = r.entries;
  j["empty_entries"] = r.empty_entries;
  j["entries_past_vertices"] = r.entries_past_vertices;
  j["edges"] = r.edges;
  j["self_loops"] = r.self_loops;
  j["edges_with_polynomials"] = r.edges_with_polynomials;
  j["edges_without_polynomials"] = r.edges_without_polynomials;
  j["edges_without_duration"] = r.edges_without_duration;
  j["state_mismatches"] = r.state_mismatches;
  j["polynomial_endpoint_mismatches"] = r.polynomial_endpoint_mismatches;
  j["max_endpoint_error"] = r.max_endpoint_error;
  j["edges_breaking_limits"] = r.edges_breaking_limits;
  j["edges_breaking_vmax"] = r.edges_breaking_vmax;
  j["edges_breaking_amax"] = r.edges_breaking_amax;
  j["edges_breaking_jmax"] = r.edges_breaking_jmax;
  j["edges_dropped_for_limits"] = r.edges_dropped_for_limits;
  j["worst_limit_ratio"] = r.worst_limit_ratio;
  j["costs_checked"] = r.costs_checked;
  j["costs_disagreeing"] = r.costs_disagreeing;
  j["max_cost_relative_difference"] = r.max_cost_relative_difference;
  j["mean_cost_relative_difference"] = r.mean_cost_relative_difference;
  j["costs_matching_rho_T"] = r.costs_matching_rho_T;
  j["costs_matching_rho_T2"] = r.costs_matching_rho_T2;
  j["costs_matching_time_only"] = r.costs_matching_time_only;
  j["costs_matching_euclidean"] = r.costs_matching_euclidean;
  j["dispersion_entries_infinite"] = r.dispersion_entries_infinite;
  j["edge_factor"] = r.edge_factor;
  j["searchable"] = r.searchable;
  j["notes"] = r.notes;
  return j.dump(2);
}

std::string authors_report_text(const AuthorsImportReport& r) {
  std::string s = fmt::format("{}: {} lattice, d = {}, q = {}, {}, rho = {}, max_state = [{}]\n", r.file, r.mp_type, r.dim, r.order,
                              r.tiled ? fmt::format("tiled ({} tiles, period {} m)", r.tiles, r.tile_period) : "untiled", r.rho,
                              fmt::join(r.max_state, ", "));
  s += fmt::format("  vertices: {}   table: {} rows x {} columns, {} empty\n", r.vertices, r.rows, r.vertices, r.empty_entries);
  s += fmt::format("  edges imported: {} ({} with polynomials, {} cost only; {} self loops dropped)\n", r.edges,
                   r.edges_with_polynomials, r.edges_without_polynomials, r.self_loops);
  if (r.edges_with_polynomials > 0) {
    s += fmt::format("  breaking the file's limits: {} (vmax {}, amax {}, jmax {}); worst {:.4g} x the bound\n", r.edges_breaking_limits,
                     r.edges_breaking_vmax, r.edges_breaking_amax, r.edges_breaking_jmax, r.worst_limit_ratio);
    s += fmt::format("  stored cost vs rho*T + integral |u|^2: {} of {} disagree (max {:.3g}%, mean {:.3g}%); match rho*T+J {}, rho*T^2+J {}, rho*T {}\n",
                     r.costs_disagreeing, r.costs_checked, 100 * r.max_cost_relative_difference,
                     100 * r.mean_cost_relative_difference, r.costs_matching_rho_T, r.costs_matching_rho_T2,
                     r.costs_matching_time_only);
  }
  s += fmt::format("  searchable: {}\n", r.searchable ? "yes" : "no (cost-only edges)");
  for (const auto& n : r.notes) s += "  note: " + n + "\n";
  return s;
}

}  // namespace canopy
