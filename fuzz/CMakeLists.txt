# Fuzz targets: libFuzzer binaries built with clang++ (-fsanitize=fuzzer,address,undefined) beside the
# main g++ build, and ctests (label `fuzz`) that run each for a bounded time on a generated seed corpus.
# One folder per topic; every folder here with a CMakeLists.txt is added.
#
# wayfinder_fuzz_target(NAME n SOURCES a.cc ... [LINK_FLAGS -lz ...]) builds build/fuzz/<n> when clang
# with libFuzzer works here, and sets WAYFINDER_FUZZ_<n> to its path; without clang the topic's
# ctests skip (exit 77) with a message instead of failing.
find_program(WAYFINDER_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
set(WAYFINDER_FUZZ_AVAILABLE OFF)
if(WAYFINDER_CLANGXX)
  # Probe once: clang alone is not enough, libFuzzer's runtime (libclang-rt-*-dev) must link too.
  set(probe_dir "${CMAKE_CURRENT_BINARY_DIR}/probe")
  file(MAKE_DIRECTORY "${probe_dir}")
  file(WRITE "${probe_dir}/probe.cc"
       "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
  execute_process(
    COMMAND "${WAYFINDER_CLANGXX}" -fsanitize=fuzzer,address,undefined probe.cc -o probe
    WORKING_DIRECTORY "${probe_dir}" RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(WAYFINDER_FUZZ_AVAILABLE ON)
  else()
    message(STATUS "fuzz: ${WAYFINDER_CLANGXX} cannot link -fsanitize=fuzzer (install "
                   "libclang-rt-14-dev); fuzz tests will be skipped")
  endif()
else()
  message(STATUS "fuzz: clang++ not found; fuzz tests will be skipped")
endif()

function(wayfinder_fuzz_target)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LINK_FLAGS" ${ARGN})
  set(out "${PROJECT_BINARY_DIR}/fuzz/${ARG_NAME}")
  set(WAYFINDER_FUZZ_${ARG_NAME} "${out}" PARENT_SCOPE)
  if(NOT WAYFINDER_FUZZ_AVAILABLE)
    return()
  endif()
  # Every header under the repository may be included; depend on them so edits rebuild the target.
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/common/*.h"
       "${PROJECT_SOURCE_DIR}/belt_model/*.h")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND "${WAYFINDER_CLANGXX}" -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I "${PROJECT_SOURCE_DIR}" ${ARG_SOURCES} ${ARG_LINK_FLAGS} -o "${out}"
    DEPENDS ${ARG_SOURCES} ${headers}
    COMMENT "Building fuzz target ${ARG_NAME} with ${WAYFINDER_CLANGXX}"
    VERBATIM)
  add_custom_target(${ARG_NAME} ALL DEPENDS "${out}")
endfunction()

# wayfinder_fuzz_skip_test(NAME n): the stand-in ctest when fuzzing is unavailable.
function(wayfinder_fuzz_skip_test)
  cmake_parse_arguments(ARG "" "NAME" "" ${ARGN})
  add_test(NAME ${ARG_NAME}
           COMMAND sh -c "echo 'clang++ with libFuzzer (clang, libclang-rt-14-dev) not found: skipping ${ARG_NAME}'; exit 77")
  set_tests_properties(${ARG_NAME} PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
endfunction()

wayfinder_add_topic_folders()
