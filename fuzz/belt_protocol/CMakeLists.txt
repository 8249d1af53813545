# The belt protocol's decoder under libFuzzer, run for 20 s (or 5 million inputs) by ctest on a seed
# corpus of valid and broken frames that make_seeds writes.
wayfinder_fuzz_target(NAME belt_protocol_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_protocol_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
  LINK_FLAGS -lz)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.belt_protocol)
  return()
endif()

add_executable(belt_protocol_fuzz_seeds make_seeds.cc)
target_link_libraries(belt_protocol_fuzz_seeds PRIVATE wayfinder::belt_model)
target_compile_options(belt_protocol_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME fuzz.belt_protocol_seeds COMMAND belt_protocol_fuzz_seeds "${seeds}")
set_tests_properties(fuzz.belt_protocol_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP belt_fuzz_seeds)
# A fresh working corpus each run (fixed -seed): new inputs go there, the seeds stay as generated.
add_test(NAME fuzz.belt_protocol
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_belt_protocol_fuzz}' -seed=1 -max_total_time=20 -runs=5000000 -max_len=1024 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${seeds}'")
set_tests_properties(fuzz.belt_protocol PROPERTIES
  LABELS fuzz FIXTURES_REQUIRED belt_fuzz_seeds TIMEOUT 120)
