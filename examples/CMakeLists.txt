# Programs that use the library as a user would (numbered like Ruckig's examples; the Python
# twins are in examples/python/). Built with the project and run briefly by ctest (label
# examples), so they keep compiling and working. examples/consumer is a separate project built
# against an installed canopy (tests: install.consumer_builds).
foreach(name 01_build_lattice 02_plan_on_map 03_fly_mission)
  add_executable(canopy_example_${name} ${name}.cpp)
  set_target_properties(canopy_example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(canopy_example_${name} PRIVATE canopy::canopy)
  canopy_warnings(canopy_example_${name})
endforeach()

if(CANOPY_BUILD_TESTS)
  set(lattice ${CMAKE_CURRENT_BINARY_DIR}/test2d.lattice)
  add_test(NAME examples.01_build_lattice
    COMMAND canopy_example_01_build_lattice ${PROJECT_SOURCE_DIR}/data/lattices/test2d.yaml ${lattice})
  set_tests_properties(examples.01_build_lattice PROPERTIES FIXTURES_SETUP example_lattice)
  add_test(NAME examples.02_plan_on_map COMMAND canopy_example_02_plan_on_map ${lattice})
  add_test(NAME examples.03_fly_mission COMMAND canopy_example_03_fly_mission ${lattice})
  set_tests_properties(examples.02_plan_on_map examples.03_fly_mission PROPERTIES FIXTURES_REQUIRED example_lattice)
  set_tests_properties(examples.01_build_lattice examples.02_plan_on_map examples.03_fly_mission
    PROPERTIES LABELS "examples" TIMEOUT 300)
endif()
