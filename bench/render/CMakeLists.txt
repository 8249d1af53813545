wayfinder_bench(NAME render_bench SOURCES render_bench.cc LIBS wayfinder::sim)
