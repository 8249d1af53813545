# The real-plan annotations reader (worlds/annotations.h) under libFuzzer, run for 5 s by ctest on seeds
# that make_seeds writes, plus the CMU-Q graphs of ../shared/data/floorplans_cmuq when present.
wayfinder_fuzz_target(NAME annotations_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/annotations_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/worlds/annotations.cc"
  INCLUDES /usr/include/eigen3)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.annotations)
  return()
endif()

add_executable(annotations_fuzz_seeds make_seeds.cc)
target_compile_options(annotations_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME fuzz.annotations_seeds
  COMMAND annotations_fuzz_seeds "${seeds}" "${PROJECT_SOURCE_DIR}/../shared/data/floorplans_cmuq")
set_tests_properties(fuzz.annotations_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP annotations_fuzz_seeds)
# A fresh working corpus each run (fixed -seed); the largest shipped graph is 17 KB.
add_test(NAME fuzz.annotations
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_annotations_fuzz}' -seed=1 -max_total_time=5 -max_len=32768 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${seeds}'")
set_tests_properties(fuzz.annotations PROPERTIES
  LABELS fuzz FIXTURES_REQUIRED annotations_fuzz_seeds TIMEOUT 60)
