# The plan truth reader (worlds/plan_truth.h) under libFuzzer, run for 5 s by ctest on seeds that
# make_seeds writes (generated plans' truths and a hand-made one with broken variants).
wayfinder_fuzz_target(NAME plan_truth_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/plan_truth_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/worlds/plan_truth.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES /usr/include/eigen3)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.plan_truth)
  return()
endif()

add_executable(plan_truth_fuzz_seeds make_seeds.cc)
target_link_libraries(plan_truth_fuzz_seeds PRIVATE wayfinder::worlds)
target_compile_options(plan_truth_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME fuzz.plan_truth_seeds COMMAND plan_truth_fuzz_seeds "${seeds}")
set_tests_properties(fuzz.plan_truth_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP plan_truth_fuzz_seeds)
add_test(NAME fuzz.plan_truth
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_plan_truth_fuzz}' -seed=1 -max_total_time=5 -max_len=131072 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${seeds}'")
set_tests_properties(fuzz.plan_truth PROPERTIES
  LABELS fuzz FIXTURES_REQUIRED plan_truth_fuzz_seeds TIMEOUT 60)
