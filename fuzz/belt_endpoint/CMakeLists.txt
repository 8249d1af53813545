# The endpoint parser (--listen, --connect) and the secret-file reader (--secret-file) under
# libFuzzer, run by ctest for 5 s with a fixed seed on seeds/: the documented endpoints and secret
# files of README.md and docs/belt_protocol.md, as a user would write them.
wayfinder_fuzz_target(NAME belt_endpoint_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/belt_endpoint_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_protocol.cc"
          "${PROJECT_SOURCE_DIR}/belt_model/belt_auth.cc"
  LINK_FLAGS -lz -lnettle)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.belt_endpoint)
  return()
endif()

set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
# A fresh working corpus each run (fixed -seed): new inputs go there, the checked-in seeds stay.
add_test(NAME fuzz.belt_endpoint
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_belt_endpoint_fuzz}' -seed=1 -max_total_time=5 -max_len=256 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${CMAKE_CURRENT_SOURCE_DIR}/seeds'")
set_tests_properties(fuzz.belt_endpoint PROPERTIES LABELS fuzz TIMEOUT 60)
