# Google Benchmark micro-benchmarks: bench/*_bench.cpp, one executable each.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE canopy::canopy benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE CANOPY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CANOPY_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/data/reference")
  canopy_warnings(${name})
endforeach()

# The full soak run of issue 8 (not a Google Benchmark: prints a summary table).
add_executable(soak soak.cpp)
target_link_libraries(soak PRIVATE canopy::canopy)
target_include_directories(soak PRIVATE ${PROJECT_SOURCE_DIR}/tests)
canopy_warnings(soak)

# Wall-clock budget overrun with the other core busy (issue 8; prints a table).
add_executable(budget_load budget_load.cpp)
target_link_libraries(budget_load PRIVATE canopy::canopy)
target_include_directories(budget_load PRIVATE ${PROJECT_SOURCE_DIR}/tests)
canopy_warnings(budget_load)
