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
  set(header_globs "${PROJECT_SOURCE_DIR}/common/*.h" "${PROJECT_SOURCE_DIR}/belt_model/*.h"
                   "${PROJECT_SOURCE_DIR}/fuzz/*.h")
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

# wayfinder_fuzz_topic(NAME n SOURCES a.cc ... [INCLUDES ...] [LINK_FLAGS ...] [COMPILE_FLAGS ...]
#                      MAX_LEN bytes [SECONDS s] [RUNS n]
#                      {SEED_WRITER make_seeds.cc [SEED_WRITER_LIBS ...] [SEED_WRITER_ARGS ...]
#                       | SEED_COPY glob | SEED_DIR dir})
# is one topic folder: the fuzz target <n>_fuzz (wayfinder_fuzz_target, the first four arguments) and
# its ctests, label fuzz. fuzz.<n> runs the target for SECONDS (5) from the fixed -seed=1, or until
# RUNS inputs when given, on a fresh working corpus (build/fuzz/<n>/corpus) plus the seed folder, with
# inputs up to MAX_LEN bytes, a 1 GiB memory limit and 5 s per input. The seeds come from one of:
#   SEED_WRITER: the program <n>_fuzz_seeds built from that source (with fuzz/seed_writer.h, linking
#     SEED_WRITER_LIBS), which the fixture test fuzz.<n>_seeds runs as `<n>_fuzz_seeds SEEDS
#     SEED_WRITER_ARGS...` to write build/fuzz/<n>/seeds;
#   SEED_COPY: the fixture test fuzz.<n>_seeds copies the files matching the shell glob there instead;
#   SEED_DIR: a checked-in folder, used as it is (no fixture).
# Without clang with libFuzzer, fuzz.<n> is a stand-in that skips (exit 77) with a message.
function(wayfinder_fuzz_topic)
  cmake_parse_arguments(ARG "" "NAME;MAX_LEN;SECONDS;RUNS;SEED_WRITER;SEED_COPY;SEED_DIR"
                        "SOURCES;INCLUDES;LINK_FLAGS;COMPILE_FLAGS;SEED_WRITER_LIBS;SEED_WRITER_ARGS"
                        ${ARGN})
  set(test "fuzz.${ARG_NAME}")
  set(fuzzer "${ARG_NAME}_fuzz")
  wayfinder_fuzz_target(NAME ${fuzzer} SOURCES ${ARG_SOURCES} INCLUDES ${ARG_INCLUDES}
                        LINK_FLAGS ${ARG_LINK_FLAGS} COMPILE_FLAGS ${ARG_COMPILE_FLAGS})
  if(NOT WAYFINDER_FUZZ_AVAILABLE)
    add_test(NAME ${test}
             COMMAND sh -c "echo 'clang++ with libFuzzer (clang, libclang-rt-14-dev) not found: skipping ${test}'; exit 77")
    set_tests_properties(${test} PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
    return()
  endif()

  set(fixture "${fuzzer}_seeds")
  set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
  if(ARG_SEED_WRITER)
    add_executable(${fixture} ${ARG_SEED_WRITER})
    target_include_directories(${fixture} PRIVATE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(${fixture} PRIVATE ${ARG_SEED_WRITER_LIBS})
    target_compile_options(${fixture} PRIVATE -Wall -Wextra)
    add_test(NAME ${test}_seeds COMMAND ${fixture} "${seeds}" ${ARG_SEED_WRITER_ARGS})
  elseif(ARG_SEED_COPY)
    add_test(NAME ${test}_seeds
             COMMAND sh -c "rm -rf '${seeds}' && mkdir -p '${seeds}' && cp ${ARG_SEED_COPY} '${seeds}'/")
  elseif(ARG_SEED_DIR)
    set(seeds "${ARG_SEED_DIR}")
    set(fixture "")
  else()
    message(FATAL_ERROR "wayfinder_fuzz_topic(${ARG_NAME}): give SEED_WRITER, SEED_COPY or SEED_DIR")
  endif()
  if(fixture)
    set_tests_properties(${test}_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP ${fixture})
  endif()

  if(NOT ARG_SECONDS)
    set(ARG_SECONDS 5)
  endif()
  set(runs "")
  if(ARG_RUNS)
    set(runs "-runs=${ARG_RUNS} ")
  endif()
  # A fresh working corpus each run (fixed -seed): new inputs go there, the seeds stay as they are.
  set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus")
  add_test(NAME ${test}
    COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${WAYFINDER_FUZZ_${fuzzer}}' -seed=1 -max_total_time=${ARG_SECONDS} ${runs}-max_len=${ARG_MAX_LEN} -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 '${work}' '${seeds}'")
  set_tests_properties(${test} PROPERTIES LABELS fuzz TIMEOUT 120)
  if(fixture)
    set_tests_properties(${test} PROPERTIES FIXTURES_REQUIRED ${fixture})
  endif()
endfunction()

# Header folders of the system libraries the parsers include, for INCLUDES (OpenCV's are in
# OpenCV_INCLUDE_DIRS already).
get_target_property(WAYFINDER_FUZZ_EIGEN_INCLUDES Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)

wayfinder_add_topic_folders()
