wayfinder_test(NAME worlds_gen_test
  SOURCES plan_generator_test.cc
  LIBS wayfinder::worlds opencv_imgcodecs opencv_imgproc)
