wayfinder_bench(NAME worlds_build_bench SOURCES worlds_build_bench.cc LIBS wayfinder::worlds wayfinder::sim)
