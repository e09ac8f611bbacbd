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
