wayfinder_test(NAME run_outputs_test
  SOURCES run_outputs_test.cc
  LIBS wayfinder::sensors opencv_imgcodecs nlohmann_json::nlohmann_json
  LABELS egl)
add_dependencies(run_outputs_test wayfinder)
