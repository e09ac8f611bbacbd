#pragma once
/// @file Parsing helpers shared by the subcommands.
#include <string>
#include <vector>

#include "canopy/core/state.hpp"

namespace canopy::cli {

/// "1, 2.5,-3" -> {1, 2.5, -3}; throws InvalidArgument naming `what` on anything that is
/// not a finite number, or on an empty list.
std::vector<double> parse_numbers(const std::string& text, const std::string& what);

/// A state from "p..." / "p... v..." / "p... v... a..." (d, 2d or 3d numbers); what is left
/// out is zero. Throws InvalidArgument naming `what` when the count fits none of these.
State parse_state(const std::string& text, int dim, int order, const std::string& what);

/// A position of exactly `dim` numbers.
VecX parse_position(const std::string& text, int dim, const std::string& what);

}  // namespace canopy::cli
