wayfinder_bench(NAME loop_bench SOURCES loop_bench.cc LIBS wayfinder::scenarios)
