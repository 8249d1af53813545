# The depth PNG reader under libFuzzer for 5 s, on seeds that make_seeds writes: generated PNGs and, when
# ../shared/data/tum_fr1_xyz is present, real depth from it.
wayfinder_fuzz_target(NAME depth_png_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/depth_png_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/depth_io.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_imgcodecs -lopencv_imgproc -lopencv_core)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.depth_png)
  return()
endif()

add_executable(depth_png_fuzz_seeds make_seeds.cc)
target_link_libraries(depth_png_fuzz_seeds PRIVATE opencv_imgcodecs opencv_core z)
target_compile_options(depth_png_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz.depth_png_seeds
  COMMAND depth_png_fuzz_seeds "${seeds}" "${PROJECT_SOURCE_DIR}/../shared/data/tum_fr1_xyz")
set_tests_properties(fuzz.depth_png_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP depth_png_fuzz_seeds)
wayfinder_fuzz_test(NAME fuzz.depth_png FUZZER "${WAYFINDER_FUZZ_depth_png_fuzz}" SEEDS "${seeds}"
  MAX_LEN 16384 FIXTURE depth_png_fuzz_seeds)
