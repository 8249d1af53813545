add_executable(loop_bench loop_bench.cc)
target_link_libraries(loop_bench PRIVATE wayfinder::scenarios benchmark::benchmark)
target_compile_definitions(loop_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(loop_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
