# The plan truth reader (worlds/plan_truth.h) under libFuzzer, run for 5 s by ctest on seeds that
# make_seeds writes (generated plans' truths and a hand-made one with broken variants).
wayfinder_fuzz_topic(NAME plan_truth
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/plan_truth_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/worlds/plan_truth.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES}
  MAX_LEN 131072
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS wayfinder::worlds)
