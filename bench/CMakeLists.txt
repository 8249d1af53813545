# Benchmarks (Google Benchmark): figures for closing notes, never pass/fail tests. One folder per topic;
# every folder here with a CMakeLists.txt is added. Binaries land in build/bench/.
find_package(benchmark REQUIRED)

# The program's heap policy, linked into every benchmark (see heap_policy.h).
add_library(wf_bench_heap OBJECT heap_policy.cc)
target_link_libraries(wf_bench_heap PUBLIC wayfinder::common)

# wayfinder_bench(NAME <name> SOURCES ... [LIBS ...]): a benchmark program in build/bench/, with
# WAYFINDER_SOURCE_DIR defined (for scenario files and ../shared/data).
function(wayfinder_bench)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES} $<TARGET_OBJECTS:wf_bench_heap>)
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} wayfinder::common benchmark::benchmark)
  target_compile_definitions(${ARG_NAME} PRIVATE WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
endfunction()

wayfinder_add_topic_folders()
