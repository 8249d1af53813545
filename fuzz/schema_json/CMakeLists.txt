# The parsed-schema JSON reader under libFuzzer for 5 s, on seeds that make_seeds writes.
wayfinder_fuzz_target(NAME schema_json_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/schema_json_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/navstack/schema.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES})

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.schema_json)
  return()
endif()

add_executable(schema_json_fuzz_seeds make_seeds.cc)
target_link_libraries(schema_json_fuzz_seeds PRIVATE wayfinder::navstack)
target_compile_options(schema_json_fuzz_seeds PRIVATE -Wall -Wextra)

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz.schema_json_seeds COMMAND schema_json_fuzz_seeds "${seeds}")
set_tests_properties(fuzz.schema_json_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP schema_json_fuzz_seeds)
wayfinder_fuzz_test(NAME fuzz.schema_json FUZZER "${WAYFINDER_FUZZ_schema_json_fuzz}" SEEDS "${seeds}"
  MAX_LEN 8192 FIXTURE schema_json_fuzz_seeds)
