# The real-plan annotations reader (worlds/annotations.h) under libFuzzer, run for 5 s by ctest on seeds
# that make_seeds writes, plus the CMU-Q graphs of ../shared/data/floorplans_cmuq when present; the
# largest shipped graph is 17 KB.
wayfinder_fuzz_topic(NAME annotations
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/annotations_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/worlds/annotations.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES}
  MAX_LEN 32768
  SEED_WRITER make_seeds.cc
  SEED_WRITER_ARGS "${PROJECT_SOURCE_DIR}/../shared/data/floorplans_cmuq")
