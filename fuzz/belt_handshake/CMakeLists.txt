# The belt server's handshake state machine (protocol::ServerHandshake) under libFuzzer, run by ctest
# for 5 s with a fixed seed on the client byte streams that make_seeds writes with the real encoder.
wayfinder_fuzz_target(NAME belt_handshake_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_handshake_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_auth.cc"
  LINK_FLAGS -lz -lnettle)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.belt_handshake)
  return()
endif()

add_executable(belt_handshake_fuzz_seeds make_seeds.cc)
target_link_libraries(belt_handshake_fuzz_seeds PRIVATE wayfinder::belt_model)
target_compile_options(belt_handshake_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME fuzz.belt_handshake_seeds COMMAND belt_handshake_fuzz_seeds "${seeds}")
set_tests_properties(fuzz.belt_handshake_seeds PROPERTIES
  LABELS fuzz FIXTURES_SETUP belt_handshake_fuzz_seeds)
# A fresh working corpus each run (fixed -seed): new inputs go there, the seeds stay as generated.
add_test(NAME fuzz.belt_handshake
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_belt_handshake_fuzz}' -seed=1 -max_total_time=5 -max_len=1024 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${seeds}'")
set_tests_properties(fuzz.belt_handshake PROPERTIES
  LABELS fuzz FIXTURES_REQUIRED belt_handshake_fuzz_seeds TIMEOUT 60)
