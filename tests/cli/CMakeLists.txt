wayfinder_test(NAME cli_render_test
  SOURCES render_cli_test.cc world_generate_cli_test.cc usage_cli_test.cc
  LIBS wayfinder::sensors nlohmann_json::nlohmann_json opencv_imgcodecs
  LABELS egl)
add_dependencies(cli_render_test wayfinder)
