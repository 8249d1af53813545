add_library(wf_corridor_truth STATIC corridor_truth.cc)
target_link_libraries(wf_corridor_truth PUBLIC wayfinder::worlds)
add_library(wf_world_probe STATIC world_probe.cc)
target_link_libraries(wf_world_probe PUBLIC wayfinder::worlds wayfinder::sim)

wayfinder_test(NAME worlds_build_test
  SOURCES building_test.cc
  LIBS wf_corridor_truth wf_world_probe wayfinder::worlds wayfinder::sim opencv_imgcodecs opencv_imgproc
       nlohmann_json::nlohmann_json)
wayfinder_test(NAME worlds_generated_test
  SOURCES generated_world_test.cc
  LIBS wf_world_probe wayfinder::worlds wayfinder::sim opencv_imgcodecs)
wayfinder_test(NAME worlds_render_test
  SOURCES world_render_test.cc
  LIBS wf_corridor_truth wf_world_probe wayfinder::worlds wayfinder::sim opencv_imgcodecs opencv_imgproc
  LABELS egl)
wayfinder_test(NAME worlds_cli_test
  SOURCES world_cli_test.cc
  LIBS wf_corridor_truth wayfinder::worlds opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
add_dependencies(worlds_cli_test wayfinder)
