# GoogleTest suites, one folder per module. Tests that need an EGL context carry the ctest label `egl`;
# tests that read ../shared/data carry `data` and skip with a message when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

# wayfinder_test(NAME name SOURCES a.cc ... LIBS ... [LABELS ...])
function(wayfinder_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} wf_test_support GTest::gtest GTest::gtest_main)
  target_compile_options(${ARG_NAME} PRIVATE -Wall -Wextra)
  set(properties ENVIRONMENT "OMP_THREAD_LIMIT=1")
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_MODE PRE_TEST PROPERTIES ${properties})
endfunction()

add_library(wf_test_support STATIC support/test_support.cc)
target_include_directories(wf_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(wf_test_support PUBLIC GTest::gtest wayfinder::common)
target_compile_definitions(wf_test_support PUBLIC
  WAYFINDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WAYFINDER_BINARY="$<TARGET_FILE:wayfinder>")

wayfinder_add_topic_folders()
