add_executable(worlds_build_bench worlds_build_bench.cc)
target_link_libraries(worlds_build_bench PRIVATE wayfinder::worlds wayfinder::sim benchmark::benchmark)
target_compile_definitions(worlds_build_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(worlds_build_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
