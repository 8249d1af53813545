# The scenario YAML loader under libFuzzer for 5 s, seeded with every shipped scenarios/*.yaml.
find_package(PkgConfig REQUIRED)
pkg_check_modules(WF_FUZZ_YAML REQUIRED yaml-cpp)
wayfinder_fuzz_topic(NAME scenario_yaml
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/scenario_yaml_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/scenarios/scenario.cc"
          "${PROJECT_SOURCE_DIR}/scenarios/tunables.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lyaml-cpp
  MAX_LEN 4096
  SEED_COPY "'${PROJECT_SOURCE_DIR}'/scenarios/*.yaml")
