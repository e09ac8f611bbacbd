cmake_minimum_required(VERSION 3.25)
project(canopy VERSION 0.1.0 DESCRIPTION "Adaptive minimum-dispersion search-based motion planning for quadrotors"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CANOPY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CANOPY_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(CANOPY_BUILD_APPS "Build the canopy command" ON)
option(CANOPY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CANOPY_WERROR "Treat warnings as errors" OFF)
option(CANOPY_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang; implies the sanitizers)" OFF)
option(CANOPY_BUILD_HEAVY_TESTS "Build the heavy (*_heavy_test.cpp) tests and the install test" ON)
option(CANOPY_PCH "Precompiled headers for the heavy third-party headers (tests, the canopy command)" ON)

include(GNUInstallDirs)
include(cmake/CanopyModules.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
# Used only inside the map module (PNG images of map_server maps).
find_package(PNG REQUIRED)

# Modules, bottom to top: each links only the modules below it (docs/architecture.md).
canopy_module(core     DEPS Eigen3::Eigen fmt::fmt)
canopy_module(bvp      DEPS canopy::core)
canopy_module(lattice  DEPS canopy::bvp TBB::tbb yaml-cpp nlohmann_json::nlohmann_json)
canopy_module(map      DEPS canopy::core yaml-cpp PRIVATE_DEPS PNG::PNG)
canopy_module(search   DEPS canopy::lattice canopy::map TBB::tbb)
canopy_module(adaptive DEPS canopy::search)
canopy_module(mission  DEPS canopy::adaptive)
canopy_module(sim      DEPS canopy::mission)

add_library(canopy_all INTERFACE)
set_target_properties(canopy_all PROPERTIES EXPORT_NAME canopy)
target_link_libraries(canopy_all INTERFACE ${CANOPY_MODULE_TARGETS})
add_library(canopy::canopy ALIAS canopy_all)
list(APPEND CANOPY_EXPORTED_TARGETS canopy_all)

if(CANOPY_BUILD_APPS)
  add_subdirectory(apps/canopy)
  include(cmake/CanopyAppPch.cmake)
endif()

if(CANOPY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CANOPY_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is skipped")
  endif()
endif()

if(CANOPY_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/CanopyInstall.cmake)
