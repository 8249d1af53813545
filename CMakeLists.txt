# Wayfinder: a wearable indoor navigation aid and the simulator that tests it.
#
# Data flow (see DESIGN.md in the shared folder and README.md):
#   worlds (floor plan -> building -> MJCF) -> sim (MuJoCo + EGL RGB-D renderer, avatar)
#   sensors (frame types, RgbdSource, recorded/Kinect backends) -> navstack (plan parsing, routing,
#   localisation, perception, Fajen-Warren, guidance) -> belt_model (belt, cue policies, perception)
#   scenarios (runner, reports, the `wayfinder` CLI) composes them all.
#
# One library per top-level folder. Each links only what DESIGN.md allows it; tests/arch checks it.
cmake_minimum_required(VERSION 3.25)
project(wayfinder VERSION 0.1.0 LANGUAGES C CXX)  # C is required by PCL's config

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WAYFINDER_BUILD_TESTS "Build the GoogleTest suites" ON)
option(WAYFINDER_BUILD_BENCH "Build the Google Benchmark programs" ON)

include(cmake/WayfinderDeps.cmake)
include(cmake/WayfinderModule.cmake)

# Leaves first: each module may only use the ones above it in this list.
add_subdirectory(common)
add_subdirectory(sensors)
add_subdirectory(belt_model)
add_subdirectory(navstack)
add_subdirectory(worlds)
add_subdirectory(sim)
add_subdirectory(scenarios)

if(WAYFINDER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WAYFINDER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Fuzz targets (libFuzzer, built with clang) and their bounded CI runs.
if(WAYFINDER_BUILD_TESTS AND EXISTS "${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt")
  add_subdirectory(fuzz)
endif()
