# The fakenect dump's INDEX.txt and wayfinder_camera.txt readers under libFuzzer for 5 s, on seeds that
# make_seeds writes: generated files and, when ../shared/data/kinect1_fakenect is present, the real index.
wayfinder_fuzz_target(NAME fakenect_index_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/fakenect_index_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/fakenect.cc"
          "${PROJECT_SOURCE_DIR}/sensors/trajectory.cc"
          "${PROJECT_SOURCE_DIR}/sensors/camera_intrinsics.cc"
          "${PROJECT_SOURCE_DIR}/sensors/rgbd_source.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_core)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.fakenect_index)
  return()
endif()

add_executable(fakenect_index_fuzz_seeds make_seeds.cc)
target_compile_options(fakenect_index_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz.fakenect_index_seeds
  COMMAND fakenect_index_fuzz_seeds "${seeds}" "${PROJECT_SOURCE_DIR}/../shared/data/kinect1_fakenect")
set_tests_properties(fuzz.fakenect_index_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fakenect_index_fuzz_seeds)
wayfinder_fuzz_test(NAME fuzz.fakenect_index FUZZER "${WAYFINDER_FUZZ_fakenect_index_fuzz}"
  SEEDS "${seeds}" MAX_LEN 4096 FIXTURE fakenect_index_fuzz_seeds)
