# Benchmarks (Google Benchmark): figures for closing notes, never pass/fail tests.
find_package(benchmark REQUIRED)
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE wayfinder::sim benchmark::benchmark)
target_compile_definitions(render_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
