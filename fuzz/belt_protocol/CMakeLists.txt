# The belt protocol's decoder under libFuzzer, run for 20 s (or 5 million inputs) by ctest on a seed
# corpus of valid and broken frames that make_seeds writes.
wayfinder_fuzz_topic(NAME belt_protocol
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_protocol_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
  LINK_FLAGS -lz
  MAX_LEN 1024 SECONDS 20 RUNS 5000000
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS wayfinder::belt_model)
