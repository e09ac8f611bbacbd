#pragma once
/// @file canopy's data directory: the shipped lattice, world and mission configs.
#include <filesystem>
#include <string>

namespace canopy {

/// The data directory, first of: $CANOPY_DATA_DIR; the installed share/canopy/data beside the
/// running executable (<prefix>/bin/../share/canopy/data, as `cmake --install` lays it out);
/// a source tree's data/ found from the executable's directory or the working directory
/// upwards. Throws Error listing where it looked when none holds missions/default.yaml.
std::filesystem::path data_directory();

/// data_directory() / relative; throws Error naming the path when the file does not exist.
std::filesystem::path data_file(const std::string& relative);

}  // namespace canopy
