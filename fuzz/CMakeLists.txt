# Fuzz targets: libFuzzer binaries built with clang++ (-fsanitize=fuzzer,address,undefined) beside the
# main g++ build, and ctests (label `fuzz`) that run each for a bounded time on a generated seed corpus.
# One folder per topic; every folder here with a CMakeLists.txt is added.
#
# wayfinder_fuzz_target(NAME n SOURCES a.cc ... [LINK_FLAGS -lz ...] [INCLUDES dir ...]
#                       [COMPILE_FLAGS flag ...]) builds build/fuzz/<n> when clang with libFuzzer works
# here, and sets WAYFINDER_FUZZ_<n> to its path; without clang the topic's ctests skip (exit 77) with a
# message instead of failing. INCLUDES are extra -I folders (system libraries' headers: Eigen, OpenCV),
# COMPILE_FLAGS go to clang as they are; the headers beside every listed source are dependencies too.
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
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LINK_FLAGS;INCLUDES;COMPILE_FLAGS" ${ARGN})
  set(out "${PROJECT_BINARY_DIR}/fuzz/${ARG_NAME}")
  set(WAYFINDER_FUZZ_${ARG_NAME} "${out}" PARENT_SCOPE)
  if(NOT WAYFINDER_FUZZ_AVAILABLE)
    return()
  endif()
  # Every header under the repository may be included; depend on them so edits rebuild the target.
  set(header_globs "${PROJECT_SOURCE_DIR}/common/*.h" "${PROJECT_SOURCE_DIR}/belt_model/*.h")
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(src_dir "${src}" DIRECTORY)
    list(APPEND header_globs "${src_dir}/*.h")
  endforeach()
  list(REMOVE_DUPLICATES header_globs)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS ${header_globs})
  set(include_flags "")
  foreach(dir IN LISTS ARG_INCLUDES)
    list(APPEND include_flags "-I${dir}")
  endforeach()
  add_custom_command(
    OUTPUT "${out}"
    COMMAND "${WAYFINDER_CLANGXX}" -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I "${PROJECT_SOURCE_DIR}" ${include_flags} ${ARG_COMPILE_FLAGS} ${ARG_SOURCES}
            ${ARG_LINK_FLAGS} -o "${out}"
    DEPENDS ${ARG_SOURCES} ${headers}
    COMMENT "Building fuzz target ${ARG_NAME} with ${WAYFINDER_CLANGXX}"
    VERBATIM)
  add_custom_target(${ARG_NAME} ALL DEPENDS "${out}")
endfunction()

# wayfinder_fuzz_test(NAME n FUZZER path SEEDS dir MAX_LEN bytes FIXTURE f): the ctest (label fuzz) that
# runs a fuzz target for 5 s from a fixed -seed on a fresh working corpus beside the seed folder `dir`
# (which the fixture `f` writes), with a 1 GiB memory limit and 5 s per input.
function(wayfinder_fuzz_test)
  cmake_parse_arguments(ARG "" "NAME;FUZZER;SEEDS;MAX_LEN;FIXTURE" "" ${ARGN})
  set(work "${ARG_SEEDS}_work")
  add_test(NAME ${ARG_NAME}
    COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${ARG_FUZZER}' -seed=1 -max_total_time=5 -max_len=${ARG_MAX_LEN} -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${ARG_SEEDS}'")
  set_tests_properties(${ARG_NAME} PROPERTIES
    LABELS fuzz FIXTURES_REQUIRED ${ARG_FIXTURE} TIMEOUT 120)
endfunction()

# wayfinder_fuzz_skip_test(NAME n): the stand-in ctest when fuzzing is unavailable.
function(wayfinder_fuzz_skip_test)
  cmake_parse_arguments(ARG "" "NAME" "" ${ARGN})
  add_test(NAME ${ARG_NAME}
           COMMAND sh -c "echo 'clang++ with libFuzzer (clang, libclang-rt-14-dev) not found: skipping ${ARG_NAME}'; exit 77")
  set_tests_properties(${ARG_NAME} PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
endfunction()

# Header folders of the system libraries the parsers include, for INCLUDES (OpenCV's are in
# OpenCV_INCLUDE_DIRS already).
get_target_property(WAYFINDER_FUZZ_EIGEN_INCLUDES Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)

wayfinder_add_topic_folders()
