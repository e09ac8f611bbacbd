# canopy_module(NAME DEPS ... [PRIVATE_DEPS ...]) defines the library canopy_NAME (alias
# canopy::NAME) from src/NAME/*.cpp with public headers in include/canopy/NAME/. DEPS are public
# (the module's headers use them); PRIVATE_DEPS only its sources (still named in the exported
# link interface of the static library, so canopyConfig.cmake must find them too). A module without sources yet is
# an INTERFACE library so the layering exists before the code does.
set(CANOPY_MODULE_TARGETS "")
set(CANOPY_EXPORTED_TARGETS "")

function(canopy_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(CANOPY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# ASan + UBSan for everything built (libraries, tests, fuzz targets). The fuzz targets need them
# too, so CANOPY_BUILD_FUZZERS implies them.
if(CANOPY_SANITIZE OR CANOPY_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # With the sanitizers clang stops inlining Eigen's small expression evaluators (gcc still
    # does), which made the BVP tests several times slower; Eigen lets us force them inline.
    add_compile_definitions("EIGEN_STRONG_INLINE=__attribute__((always_inline)) inline")
  endif()
endif()

# With CANOPY_BUILD_FUZZERS the libraries (only they) also carry libFuzzer's coverage
# instrumentation, so one sanitizer tree serves the tests and the fuzz targets (the asan preset):
# the fuzz targets link with -fsanitize=fuzzer (fuzz/CMakeLists.txt), the tests link normally
# and the sanitizer runtime supplies no-op coverage callbacks. The numeric kernels listed in
# CANOPY_FUZZ_NO_COVERAGE (no parsing, hot in the tests: coverage doubled the BVP tests' time)
# get ASan + UBSan but no coverage feedback.
set(CANOPY_FUZZ_NO_COVERAGE core bvp CACHE STRING "Modules built without libFuzzer coverage in a fuzz build")
if(CANOPY_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CANOPY_BUILD_FUZZERS needs clang (the asan preset and scripts/fuzz.sh use clang++)")
endif()

function(canopy_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  set(target canopy_${name})
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
      PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
    target_compile_features(${target} PUBLIC cxx_std_20)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_definitions(${target} PRIVATE CANOPY_VERSION="${PROJECT_VERSION}"
                               CANOPY_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}")
    if(CANOPY_BUILD_FUZZERS AND NOT name IN_LIST CANOPY_FUZZ_NO_COVERAGE)
      target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
    canopy_warnings(${target})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${M_DEPS})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(canopy::${name} ALIAS ${target})
  set(CANOPY_MODULE_TARGETS ${CANOPY_MODULE_TARGETS} ${target} PARENT_SCOPE)
  set(CANOPY_EXPORTED_TARGETS ${CANOPY_EXPORTED_TARGETS} ${target} PARENT_SCOPE)
endfunction()
