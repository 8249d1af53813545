wayfinder_bench(NAME human_bench SOURCES human_bench.cc LIBS wayfinder::sim)
