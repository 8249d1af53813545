# The endpoint parser (--listen, --connect) and the secret-file reader (--secret-file) under
# libFuzzer, run by ctest for 5 s with a fixed seed on seeds/: the documented endpoints and secret
# files of README.md and docs/belt_protocol.md, as a user would write them.
wayfinder_fuzz_topic(NAME belt_endpoint
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_endpoint_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_auth.cc"
  LINK_FLAGS -lz -lnettle
  MAX_LEN 256
  SEED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/seeds")
