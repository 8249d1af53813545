# The scenario YAML loader under libFuzzer for 5 s, seeded with every shipped scenarios/*.yaml.
find_package(PkgConfig REQUIRED)
pkg_check_modules(WF_FUZZ_YAML REQUIRED yaml-cpp)
wayfinder_fuzz_target(NAME scenario_yaml_fuzz
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/scenario_yaml_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/scenarios/scenario.cc"
          "${PROJECT_SOURCE_DIR}/scenarios/tunables.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lyaml-cpp)

if(NOT WAYFINDER_FUZZ_AVAILABLE)
  wayfinder_fuzz_skip_test(NAME fuzz.scenario_yaml)
  return()
endif()

set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz.scenario_yaml_seeds
  COMMAND sh -c "rm -rf '${seeds}' && mkdir -p '${seeds}' && cp '${PROJECT_SOURCE_DIR}'/scenarios/*.yaml '${seeds}'/")
set_tests_properties(fuzz.scenario_yaml_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP scenario_yaml_seeds)
wayfinder_fuzz_test(NAME fuzz.scenario_yaml FUZZER "${WAYFINDER_FUZZ_scenario_yaml_fuzz}" SEEDS "${seeds}"
  MAX_LEN 4096 FIXTURE scenario_yaml_seeds)
