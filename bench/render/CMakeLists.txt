add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE wayfinder::sim benchmark::benchmark)
target_compile_definitions(render_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
