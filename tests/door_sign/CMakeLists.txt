# Door signs: the reader on synthetic images with pasted sign textures, the ask/verdict policy, and
# (egl) the head camera of an avatar in a generated building reading the door's sign.
wayfinder_test(NAME door_sign_test
  SOURCES door_sign_test.cc
  LIBS wayfinder::navstack wayfinder::worlds opencv_imgproc)
wayfinder_test(NAME door_sign_sim_test
  SOURCES door_sign_sim_test.cc
  LIBS wayfinder::navstack wayfinder::sim wayfinder::worlds opencv_imgproc opencv_imgcodecs
  LABELS egl)
wayfinder_test(NAME door_sign_scenario_test
  SOURCES door_sign_scenario_test.cc
  LIBS wayfinder::scenarios)
wayfinder_test(NAME sign_variety_test
  SOURCES sign_variety_test.cc
  LIBS wayfinder::navstack wayfinder::worlds opencv_imgproc opencv_imgcodecs)
