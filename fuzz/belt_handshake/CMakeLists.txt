# The belt server's handshake state machine (protocol::ServerHandshake) under libFuzzer, run by ctest
# for 5 s with a fixed seed on the client byte streams that make_seeds writes with the real encoder.
wayfinder_fuzz_topic(NAME belt_handshake
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_handshake_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_auth.cc"
  LINK_FLAGS -lz -lnettle
  MAX_LEN 1024
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS wayfinder::belt_model)
