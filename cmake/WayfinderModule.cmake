# wayfinder_module(NAME <name> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#
# Declares the library of one top-level folder from every .cc file in it (sub-folders excluded, so a
# module can keep tools or assets beside its code). Headers are included as "<folder>/<file>.h" from the
# repository root. Each module names exactly what it links; tests/arch checks the allowed graph.
function(wayfinder_module)
  cmake_parse_arguments(ARG "" "NAME" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
  if(sources)
    add_library(wf_${ARG_NAME} STATIC ${sources})
    target_include_directories(wf_${ARG_NAME} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(wf_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_options(wf_${ARG_NAME} PRIVATE -Wall -Wextra)
  else()
    add_library(wf_${ARG_NAME} INTERFACE)
    target_include_directories(wf_${ARG_NAME} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(wf_${ARG_NAME} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
  add_library(wayfinder::${ARG_NAME} ALIAS wf_${ARG_NAME})
endfunction()

# wayfinder_add_topic_folders(): add every sub-folder of the current folder that has a CMakeLists.txt.
# tests/, bench/ and fuzz/ keep one folder per topic, so parallel work never edits a shared list.
function(wayfinder_add_topic_folders)
  file(GLOB dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
  foreach(dir ${dirs})
    if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
      add_subdirectory("${dir}")
    endif()
  endforeach()
endfunction()
