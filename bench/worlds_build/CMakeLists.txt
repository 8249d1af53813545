add_executable(worlds_build_bench worlds_build_bench.cc)
target_link_libraries(worlds_build_bench PRIVATE wayfinder::worlds wayfinder::sim benchmark::benchmark)
set_target_properties(worlds_build_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
