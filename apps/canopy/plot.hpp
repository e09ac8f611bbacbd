#pragma once
/// @file Figures: a command writes its data as JSON and runs an embedded matplotlib script
/// (scripts/plot/NAME.py) with Debian's /usr/bin/python3 (or $CANOPY_PYTHON):
///   python3 NAME.py DATA.json OUT.png
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "canopy/map/occupancy_grid.hpp"

namespace canopy::cli {

/// (name, source) of every script in scripts/plot/, embedded at build time.
const std::vector<std::pair<std::string, std::string>>& embedded_plot_scripts();

/// Renders `png` with the embedded script `script` from `data`; throws canopy::Error with
/// python's output when the script is unknown or fails.
void make_figure(const std::string& script, const nlohmann::json& data, const std::filesystem::path& png);

/// The grid as rows of cell values (0 free, 1 unknown, 2 occupied) for a figure, viewed along
/// the axis that is neither `u` (columns) nor `v` (rows): a 2D grid or the top view of a 3D one
/// by default, a side view with (u, v) = (0, 2). A line of sight through the grid shows its worst
/// cell (occupied > unknown > free); subsampled the same way to at most `max_cells` per axis.
/// Returns {"cells": rows, "step": cells per pixel}.
nlohmann::json grid_image(const OccupancyGrid& g, int max_cells, int u = 0, int v = 1);

/// The python interpreter figures use.
std::string python_interpreter();

}  // namespace canopy::cli
