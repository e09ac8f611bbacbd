#pragma once
/// @file Figures: a command writes its data as JSON and runs an embedded matplotlib script
/// (scripts/plot/NAME.py) with Debian's /usr/bin/python3 (or $CANOPY_PYTHON):
///   python3 NAME.py DATA.json OUT.png
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace canopy::cli {

/// (name, source) of every script in scripts/plot/, embedded at build time.
const std::vector<std::pair<std::string, std::string>>& embedded_plot_scripts();

/// Renders `png` with the embedded script `script` from `data`; throws canopy::Error with
/// python's output when the script is unknown or fails.
void make_figure(const std::string& script, const nlohmann::json& data, const std::filesystem::path& png);

/// The python interpreter figures use.
std::string python_interpreter();

}  // namespace canopy::cli
