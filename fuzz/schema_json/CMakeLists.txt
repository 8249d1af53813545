# The parsed-schema JSON reader under libFuzzer for 5 s, on seeds that make_seeds writes.
wayfinder_fuzz_topic(NAME schema_json
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/schema_json_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/navstack/schema.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES}
  MAX_LEN 8192
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS wayfinder::navstack)
