# Benchmarks (Google Benchmark): figures for closing notes, never pass/fail tests. One folder per topic;
# every folder here with a CMakeLists.txt is added. Binaries land in build/bench/.
find_package(benchmark REQUIRED)
file(GLOB bench_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${bench_dirs})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
