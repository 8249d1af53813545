add_executable(human_bench human_bench.cc)
target_link_libraries(human_bench PRIVATE wayfinder::sim benchmark::benchmark)
target_compile_definitions(human_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(human_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
