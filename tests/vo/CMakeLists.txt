# Visual odometry: the real TUM subset (label data, skips when ../shared/data is absent), frames made
# by hand (blank, no depth, malformed), logs in millimetres, and `wayfinder vo` end to end.
wayfinder_test(NAME vo_test
  SOURCES vo_test.cc vo_log_test.cc
  LIBS wayfinder::navstack wayfinder::sensors wayfinder::scenarios opencv_imgcodecs opencv_imgproc
  LABELS data)
add_dependencies(vo_test wayfinder)
# Sequences rendered in a generated building through the Kinect model (EGL).
wayfinder_test(NAME vo_sim_test
  SOURCES vo_sim_test.cc
  LIBS wayfinder::navstack wayfinder::scenarios wayfinder::sim wayfinder::worlds
  LABELS egl)
