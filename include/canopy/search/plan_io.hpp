#pragma once
/// @file PLAN.json (docs/formats.md, "PLAN.json"): a plan result as JSON, and back.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "canopy/search/planner.hpp"

namespace canopy {

/// The JSON of a plan: status, message, planner, cost and duration (null unless solved),
/// epsilon, stats, dim, order, rho, limits (null for +inf) and segments
/// [{duration, coefficients: one row per axis, ascending powers, world frame}].
nlohmann::json plan_to_json(const PlanResult& result, const Planner& planner);

/// A PLAN.json read back.
struct PlanFile {
  std::string status;
  std::optional<double> cost, duration;
  int dim = 2;
  int order = 3;
  double rho = 0;
  Limits limits;
  Trajectory trajectory;
};

/// Parses PLAN.json text; throws FormatError("<file>", field, problem) on anything malformed
/// (missing keys, wrong types, ragged coefficient rows, non-finite numbers, unknown status).
PlanFile parse_plan_json(const std::string& text, const std::string& file = "PLAN.json");
/// Reads and parses a PLAN.json file (FormatError when unreadable).
PlanFile read_plan_json(const std::string& path);
/// PlanStatus from its name; nullopt when unknown.
std::optional<PlanStatus> parse_plan_status(const std::string& s);

}  // namespace canopy
