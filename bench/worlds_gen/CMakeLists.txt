wayfinder_bench(NAME plan_generator_bench SOURCES plan_generator_bench.cc LIBS wayfinder::worlds opencv_imgcodecs)
