#include "canopy/lattice/config.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <set>
#include <sstream>
#include <yaml-cpp/yaml.h>

namespace canopy {

namespace {

const std::set<std::string> kKnownKeys = {"dim",     "order", "vmax",         "amax",        "jmax",
                                          "rho",     "max_duration", "pmax",   "tiled",       "dispersion",
                                          "samples", "seed",  "edge_factor",  "max_vertices", "family",
                                          "store_polynomials", "description"};

struct Reader {
  const YAML::Node& root;
  const std::string& source;

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw FormatError(source, field, problem);
  }
  YAML::Node get(const std::string& key, bool required) const {
    YAML::Node n = root[key];
    if (!n) {
      if (required) fail(key, "missing (required)");
      return n;
    }
    if (!n.IsScalar() && key != "family") fail(key, "must be a single value");
    return n;
  }
  double number(const std::string& key, bool required, double fallback) const {
    YAML::Node n = get(key, required);
    if (!n) return fallback;
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}' is not a number", n.Scalar()));
    }
    if (std::isnan(v)) fail(key, "is NaN");
    return v;
  }
  double positive(const std::string& key, bool required, double fallback, bool allow_inf) const {
    const double v = number(key, required, fallback);
    if (!(v > 0)) fail(key, fmt::format("must be positive, got {}", v));
    if (!allow_inf && !std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  std::int64_t integer(const std::string& key, bool required, std::int64_t fallback) const {
    YAML::Node n = get(key, required);
    if (!n) return fallback;
    return to_integer(n, key);
  }
  std::int64_t to_integer(const YAML::Node& n, const std::string& field) const {
    const std::string& s = n.Scalar();
    if (s.empty() || s.find_first_not_of("+-0123456789") != std::string::npos)
      fail(field, fmt::format("'{}' is not an integer", s));
    try {
      return n.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      fail(field, fmt::format("'{}' is not an integer (or out of range)", s));
    }
  }
  bool boolean(const std::string& key, bool required, bool fallback) const {
    YAML::Node n = get(key, required);
    if (!n) return fallback;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}' is not true or false", n.Scalar()));
    }
  }
  std::string text(const std::string& key, bool required, const std::string& fallback) const {
    YAML::Node n = get(key, required);
    if (!n) return fallback;
    return n.Scalar();
  }
};

}  // namespace

void BuildConfig::validate() const {
  const auto fail = [&](const std::string& field, const std::string& problem) {
    throw FormatError(source, field, problem);
  };
  const auto& dyn = params.dynamics;
  if (dyn.dim != 2 && dyn.dim != 3) fail("dim", fmt::format("must be 2 or 3, got {}", dyn.dim));
  if (dyn.order != 2 && dyn.order != 3) fail("order", fmt::format("must be 2 or 3, got {}", dyn.order));
  const auto pos_finite = [&](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) fail(name, fmt::format("must be positive and finite, got {}", v));
  };
  pos_finite("vmax", dyn.limits.vmax);
  pos_finite("amax", dyn.limits.amax);
  if (!(dyn.limits.jmax > 0)) fail("jmax", fmt::format("must be positive (or .inf), got {}", dyn.limits.jmax));
  if (dyn.order == 2 && std::isfinite(dyn.limits.jmax)) fail("jmax", "has no meaning when order is 2");
  pos_finite("rho", params.rho);
  pos_finite("max_duration", params.max_duration);
  pos_finite("pmax", params.pmax);
  if (!(params.edge_factor >= 1) || !std::isfinite(params.edge_factor))
    fail("edge_factor", fmt::format("must be finite and >= 1, got {}", params.edge_factor));
  if (params.samples < 1) fail("samples", "must be at least 1");
  if (params.samples > 50'000'000) fail("samples", fmt::format("{} is more than 50 million", params.samples));
  if (max_vertices < 1) fail("max_vertices", "must be at least 1");
  if (max_vertices > params.samples + 1)
    fail("max_vertices", fmt::format("{} exceeds samples + 1 = {} (vertices are chosen among the samples)",
                                     max_vertices, params.samples + 1));
  if (family.empty()) fail("family", "must list at least one vertex count");
  for (std::size_t i = 0; i < family.size(); ++i) {
    if (family[i] < 1 || family[i] > max_vertices)
      fail(fmt::format("family[{}]", i), fmt::format("{} is outside 1..max_vertices ({})", family[i], max_vertices));
    if (i > 0 && family[i] <= family[i - 1])
      fail(fmt::format("family[{}]", i), "vertex counts must be strictly ascending");
  }
}

BuildConfig parse_build_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(source, fmt::format("line {}", e.mark.line + 1), fmt::format("malformed YAML: {}", e.msg));
  }
  if (!root.IsMap()) throw FormatError(source, "", "a lattice build config must be a YAML mapping of keys");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!kKnownKeys.contains(key)) throw FormatError(source, key, "unknown key");
  }
  const Reader r{root, source};
  BuildConfig cfg;
  cfg.source = source;
  auto& p = cfg.params;
  const auto dim = r.integer("dim", true, 2);
  const auto order = r.integer("order", true, 3);
  if (dim != 2 && dim != 3) r.fail("dim", fmt::format("must be 2 or 3, got {}", dim));
  if (order != 2 && order != 3) r.fail("order", fmt::format("must be 2 or 3, got {}", order));
  p.dynamics.dim = static_cast<int>(dim);
  p.dynamics.order = static_cast<int>(order);
  p.dynamics.limits.vmax = r.positive("vmax", true, 0, false);
  p.dynamics.limits.amax = r.positive("amax", true, 0, false);
  p.dynamics.limits.jmax = r.positive("jmax", false, kInf, true);
  p.rho = r.positive("rho", true, 0, false);
  p.max_duration = r.positive("max_duration", false, 20.0, false);
  p.pmax = r.positive("pmax", true, 0, false);
  p.tiled = r.boolean("tiled", true, true);
  const std::string kind = r.text("dispersion", true, "");
  try {
    p.dispersion = parse_dispersion_kind(kind);
  } catch (const InvalidArgument& e) {
    r.fail("dispersion", e.what());
  }
  const auto samples = r.integer("samples", true, 0);
  if (samples < 1) r.fail("samples", fmt::format("must be at least 1, got {}", samples));
  p.samples = static_cast<std::uint64_t>(samples);
  const auto seed = r.integer("seed", true, 0);
  if (seed < 0) r.fail("seed", fmt::format("must be non-negative, got {}", seed));
  p.seed = static_cast<std::uint64_t>(seed);
  p.edge_factor = r.number("edge_factor", false, 2.0);
  const auto maxv = r.integer("max_vertices", true, 0);
  if (maxv < 1 || maxv > 100'000'000) r.fail("max_vertices", fmt::format("must be in 1..1e8, got {}", maxv));
  cfg.max_vertices = static_cast<std::uint32_t>(maxv);
  {
    YAML::Node f = root["family"];
    if (!f) r.fail("family", "missing (required)");
    if (!f.IsSequence()) r.fail("family", "must be a list of vertex counts, e.g. [50, 100, 200]");
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string field = fmt::format("family[{}]", i);
      if (!f[i].IsScalar()) r.fail(field, "must be a vertex count");
      const auto v = r.to_integer(f[i], field);
      if (v < 1 || v > maxv) r.fail(field, fmt::format("{} is outside 1..max_vertices ({})", v, maxv));
      cfg.family.push_back(static_cast<std::uint32_t>(v));
    }
  }
  cfg.store_polynomials = r.boolean("store_polynomials", false, true);
  cfg.description = r.text("description", false, "");
  cfg.validate();
  return cfg;
}

BuildConfig read_build_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(path, "", "cannot open the lattice build config");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_build_config(ss.str(), path);
}

}  // namespace canopy
