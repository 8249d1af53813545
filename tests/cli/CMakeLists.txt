wayfinder_test(NAME cli_render_test
  SOURCES render_cli_test.cc world_generate_cli_test.cc usage_cli_test.cc
  LIBS wayfinder::sensors nlohmann_json::nlohmann_json opencv_imgcodecs
  LABELS egl)
add_dependencies(cli_render_test wayfinder)
wayfinder_test(NAME cli_detect_test
  SOURCES detect_cli_test.cc
  LIBS wayfinder::sensors wayfinder::worlds nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
add_dependencies(cli_detect_test wayfinder)
