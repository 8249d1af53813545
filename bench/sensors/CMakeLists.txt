wayfinder_bench(NAME sensors_bench SOURCES sensors_bench.cc LIBS wayfinder::sensors)
