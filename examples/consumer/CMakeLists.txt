# A minimal project using an installed canopy through find_package.
cmake_minimum_required(VERSION 3.25)
project(canopy_consumer LANGUAGES CXX)
find_package(canopy REQUIRED)
add_executable(canopy_consumer main.cpp)
target_link_libraries(canopy_consumer PRIVATE canopy::canopy)
