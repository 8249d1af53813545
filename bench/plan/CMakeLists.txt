wayfinder_bench(NAME plan_bench SOURCES plan_bench.cc
  LIBS wayfinder::navstack opencv_imgcodecs opencv_imgproc opencv_freetype)
