# Precompiled header of the canopy command (apps/canopy): CLI11 2.1 is header-only and most
# cmd_*.cpp / bench_*.cpp include it with nlohmann json, fmt and Eigen; parsing those once
# instead of once per file is a large part of the command's build time. canopy_cli has the same
# compile flags as canopy_cli_lib, so it reuses the header.
if(CANOPY_PCH AND TARGET canopy_cli_lib)
  target_precompile_headers(canopy_cli_lib PRIVATE
    <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Core> <tbb/parallel_for.h>
    <algorithm> <cmath> <cstdio> <filesystem> <fstream> <functional> <map> <memory> <string>
    <vector>)
  target_precompile_headers(canopy_cli REUSE_FROM canopy_cli_lib)
endif()
