wayfinder_bench(NAME plan_matcher_bench SOURCES plan_matcher_bench.cc
  LIBS wayfinder::navstack wayfinder::worlds opencv_imgcodecs opencv_imgproc)
