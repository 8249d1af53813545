add_executable(plan_bench plan_bench.cc)
target_link_libraries(plan_bench PRIVATE wayfinder::navstack benchmark::benchmark opencv_imgcodecs opencv_imgproc opencv_freetype)
target_compile_definitions(plan_bench PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(plan_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
