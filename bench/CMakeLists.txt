# Benchmarks (Google Benchmark): figures for closing notes, never pass/fail tests. One folder per topic;
# every folder here with a CMakeLists.txt is added. Binaries land in build/bench/.
find_package(benchmark REQUIRED)
wayfinder_add_topic_folders()
