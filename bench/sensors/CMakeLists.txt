add_executable(sensors_bench sensors_bench.cc)
target_link_libraries(sensors_bench PRIVATE wayfinder::sensors benchmark::benchmark)
target_compile_definitions(sensors_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(sensors_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
