# The composition root: scenario runner, metrics, reports, and the `wayfinder` command line.
wayfinder_module(NAME scenarios
  PUBLIC_DEPS wayfinder::common wayfinder::sensors wayfinder::belt_model wayfinder::navstack
              wayfinder::worlds wayfinder::sim nlohmann_json::nlohmann_json yaml-cpp
  PRIVATE_DEPS PkgConfig::ESPEAK_NG opencv_imgproc opencv_imgcodecs)

# Each subcommand is one file in cli/ that registers itself (see cli/command.h); they are compiled into
# the executable itself, not a library, so that the linker keeps every registration.
file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc")
add_executable(wayfinder ${cli_sources})
target_link_libraries(wayfinder PRIVATE wayfinder::scenarios CLI11::CLI11 opencv_imgcodecs)
target_compile_options(wayfinder PRIVATE -Wall -Wextra)
target_compile_definitions(wayfinder PRIVATE
  WAYFINDER_VERSION="${PROJECT_VERSION}" WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(wayfinder PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
