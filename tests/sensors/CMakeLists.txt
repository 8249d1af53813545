wayfinder_test(NAME sensors_test
  SOURCES camera_intrinsics_test.cc depth_io_test.cc rgbd_source_test.cc trajectory_test.cc
  LIBS wayfinder::sensors opencv_imgcodecs)
