# The TUM RGB-D text readers (lists, intrinsics.txt, trajectories) under libFuzzer for 5 s, on seeds
# that make_seeds writes: generated files and, when ../shared/data/tum_fr1_xyz is present, the real ones.
wayfinder_fuzz_target(NAME tum_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/tum_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/tum_log.cc"
          "${PROJECT_SOURCE_DIR}/sensors/trajectory.cc"
          "${PROJECT_SOURCE_DIR}/sensors/depth_io.cc"
          "${PROJECT_SOURCE_DIR}/sensors/camera_intrinsics.cc"
          "${PROJECT_SOURCE_DIR}/sensors/rgbd_source.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_imgcodecs -lopencv_imgproc -lopencv_core)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.tum)
  return()
endif()

add_executable(tum_fuzz_seeds make_seeds.cc)
target_link_libraries(tum_fuzz_seeds PRIVATE wayfinder::sensors)
target_compile_options(tum_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz.tum_seeds
  COMMAND tum_fuzz_seeds "${seeds}" "${PROJECT_SOURCE_DIR}/../shared/data/tum_fr1_xyz")
set_tests_properties(fuzz.tum_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP tum_fuzz_seeds)
wayfinder_fuzz_test(NAME fuzz.tum FUZZER "${WAYFINDER_FUZZ_tum_fuzz}" SEEDS "${seeds}" MAX_LEN 4096
  FIXTURE tum_fuzz_seeds)
