add_library(wf_avatar_guide STATIC guided_walk.cc door_walks.cc)
target_link_libraries(wf_avatar_guide PUBLIC wayfinder::sim wayfinder::worlds wf_test_support)
wayfinder_test(NAME sim_avatar_test
  SOURCES avatar_test.cc contacts_test.cc
  LIBS wf_avatar_guide wayfinder::sim)
wayfinder_test(NAME sim_avatar_building_test
  SOURCES avatar_building_test.cc
  LIBS wf_avatar_guide wayfinder::sim wayfinder::worlds opencv_imgcodecs opencv_imgproc)
wayfinder_test(NAME sim_avatar_render_test
  SOURCES avatar_render_test.cc
  LIBS wf_avatar_guide wayfinder::sim opencv_imgcodecs opencv_imgproc
  LABELS egl)
