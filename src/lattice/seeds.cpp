#include "canopy/lattice/seeds.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "canopy/core/error.hpp"

namespace canopy {

namespace {

using nlohmann::json;

void validate_set(const HeadingSet& h, const char* name, int dim, bool braking) {
  if (h.speeds.empty() && h.fractions.empty() && h.headings == 0) return;
  if (h.speeds.empty() && h.fractions.empty())
    throw InvalidArgument(fmt::format("seeds.{}.speeds: must list at least one speed (or fraction)", name));
  for (std::size_t i = 0; i < h.fractions.size(); ++i)
    if (!(h.fractions[i] > 0 && h.fractions[i] <= 1))
      throw InvalidArgument(fmt::format("seeds.{}.fractions[{}]: must be in (0, 1], got {}", name, i, h.fractions[i]));
  for (std::size_t i = 0; i < h.speeds.size(); ++i)
    if (!(h.speeds[i] > 0))
      throw InvalidArgument(fmt::format("seeds.{}.speeds[{}]: must be positive (or .inf), got {}", name, i, h.speeds[i]));
  try {
    (void)heading_directions(dim, h.headings);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(fmt::format("seeds.{}.headings: {}", name, e.what()));
  }
  if (braking && (!(h.deceleration > 0) || !std::isfinite(h.deceleration)))
    throw InvalidArgument(fmt::format("seeds.{}.deceleration: must be positive and finite, got {}", name, h.deceleration));
  if (!braking && h.deceleration != 0) throw InvalidArgument(fmt::format("seeds.{}: deceleration is for braking seeds", name));
}

/// Largest s <= speed with |s * u_i| <= bound on every axis.
double clip_to_box(double speed, const VecX& u, double bound) {
  double m = 0;
  for (int i = 0; i < u.size(); ++i) m = std::max(m, std::abs(u[i]));
  if (!std::isfinite(bound) || m == 0) return speed;
  return std::min(speed, bound / m);
}

json set_json(const HeadingSet& h, bool braking) {
  json j;
  json sp = json::array();
  for (double s : h.speeds) sp.push_back(std::isfinite(s) ? json(s) : json("inf"));
  j["speeds"] = sp;
  if (!h.fractions.empty()) j["fractions"] = h.fractions;
  j["headings"] = h.headings;
  if (braking) j["deceleration"] = h.deceleration;
  return j;
}

HeadingSet set_from_json(const json& j, bool braking) {
  HeadingSet h;
  if (!j.is_object()) throw InvalidArgument("seed set is not an object");
  for (const auto& s : j.at("speeds")) h.speeds.push_back(s.is_string() ? kInf : s.get<double>());
  if (j.contains("fractions"))
    for (const auto& f : j.at("fractions")) h.fractions.push_back(f.get<double>());
  h.headings = j.at("headings").get<int>();
  if (braking) h.deceleration = j.at("deceleration").get<double>();
  return h;
}

}  // namespace

std::vector<VecX> heading_directions(int dim, int headings) {
  std::vector<VecX> out;
  if (dim == 2) {
    if (headings < 1 || headings > 360) throw InvalidArgument(fmt::format("2D needs 1..360 headings, got {}", headings));
    for (int k = 0; k < headings; ++k) {
      const double th = 2 * M_PI * k / headings;
      VecX u(2);
      u << std::cos(th), std::sin(th);
      for (int i = 0; i < 2; ++i)
        if (std::abs(u[i]) < 1e-15) u[i] = 0;  // exact axes
      out.push_back(u);
    }
    return out;
  }
  if (dim != 3) throw InvalidArgument(fmt::format("headings need dimension 2 or 3, got {}", dim));
  if (headings != 6 && headings != 18 && headings != 26)
    throw InvalidArgument(fmt::format("3D takes 6, 18 or 26 headings (cube directions), got {}", headings));
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) {
        const int nz = (x != 0) + (y != 0) + (z != 0);
        if (nz == 0 || (headings == 6 && nz > 1) || (headings == 18 && nz > 2)) continue;
        VecX u(3);
        u << x, y, z;
        out.push_back(u / std::sqrt(static_cast<double>(nz)));
      }
  return out;
}

void SeedSpec::validate(const Dynamics& dyn) const {
  validate_set(cruise, "cruise", dyn.dim, false);
  validate_set(braking, "braking", dyn.dim, true);
  for (std::size_t i = 0; i < states.size(); ++i) {
    const State& s = states[i];
    if (s.dim() != dyn.dim || s.order() != dyn.order)
      throw InvalidArgument(fmt::format("seeds.states[{}]: has d = {}, q = {}; the lattice d = {}, q = {}", i, s.dim(),
                                        s.order(), dyn.dim, dyn.order));
    if (const std::string why = dyn.why_not(s); !why.empty())
      throw InvalidArgument(fmt::format("seeds.states[{}]: {}", i, why));
  }
}

std::vector<State> seed_states(const SeedSpec& spec, const Dynamics& dyn) {
  spec.validate(dyn);
  const int d = dyn.dim;
  std::vector<State> out;
  const State rest(d, dyn.order);
  auto add = [&](const State& s) {
    if (s.max_abs_diff(rest) <= 1e-12) return;
    for (const auto& o : out)
      if (o.max_abs_diff(s) <= 1e-12) return;
    out.push_back(s);
  };
  auto add_set = [&](const HeadingSet& h, bool braking) {
    if (h.empty()) return;
    const auto dirs = heading_directions(d, h.headings);
    std::vector<std::pair<double, bool>> levels;  // (speed or fraction, is fraction)
    for (double speed : h.speeds) levels.emplace_back(speed, false);
    for (double f : h.fractions) levels.emplace_back(f, true);
    for (const auto& [level, is_fraction] : levels)
      for (const VecX& u : dirs) {
        State s(d, dyn.order);
        const double v = is_fraction ? level * clip_to_box(kInf, u, dyn.limits.vmax) : clip_to_box(level, u, dyn.limits.vmax);
        for (int i = 0; i < d; ++i) s(1, i) = v * u[i];
        if (braking && dyn.order == 3) {
          const double a = clip_to_box(h.deceleration, u, dyn.limits.amax);
          for (int i = 0; i < d; ++i) s(2, i) = -a * u[i];
        }
        add(s);
      }
  };
  add_set(spec.cruise, false);
  add_set(spec.braking, true);
  for (const auto& s : spec.states) add(s);
  return out;
}

std::string SeedSpec::to_json() const {
  json j = json::object();
  if (!cruise.empty()) j["cruise"] = set_json(cruise, false);
  if (!braking.empty()) j["braking"] = set_json(braking, true);
  if (!states.empty()) {
    json st = json::array();
    for (const auto& s : states) {
      json row = json::array();
      for (int k = 0; k < s.order(); ++k)
        for (int i = 0; i < s.dim(); ++i) row.push_back(s(k, i));
      st.push_back(row);
    }
    j["states"] = st;
  }
  return j.dump();
}

SeedSpec SeedSpec::from_json(const std::string& text, const Dynamics& dyn) {
  SeedSpec s;
  try {
    const json j = json::parse(text);
    if (!j.is_object()) throw InvalidArgument("not an object");
    if (j.contains("cruise")) s.cruise = set_from_json(j["cruise"], false);
    if (j.contains("braking")) s.braking = set_from_json(j["braking"], true);
    if (j.contains("states")) {
      for (const auto& row : j["states"]) {
        if (!row.is_array() || row.size() != static_cast<std::size_t>(dyn.dim * dyn.order))
          throw InvalidArgument(fmt::format("a seed state needs {} numbers", dyn.dim * dyn.order));
        State st(dyn.dim, dyn.order);
        for (int k = 0; k < dyn.order; ++k)
          for (int i = 0; i < dyn.dim; ++i) st(k, i) = row[static_cast<std::size_t>(k * dyn.dim + i)].get<double>();
        s.states.push_back(st);
      }
    }
  } catch (const json::exception& e) {
    throw InvalidArgument(fmt::format("seed states: {}", e.what()));
  }
  s.validate(dyn);
  return s;
}

}  // namespace canopy
