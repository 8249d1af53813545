# The layering rules of DESIGN.md, checked on every test run:
#  - navstack/, belt_model/ and sensors/ never include MuJoCo, EGL, GL or sim/ headers;
#  - their libraries never link MuJoCo, EGL or GL, directly or through another module.
set(link_report "${CMAKE_CURRENT_BINARY_DIR}/module_links.txt")
set(content "")
foreach(module common sensors belt_model navstack worlds sim scenarios)
  string(APPEND content "${module}: $<TARGET_PROPERTY:wf_${module},LINK_LIBRARIES> $<TARGET_PROPERTY:wf_${module},INTERFACE_LINK_LIBRARIES>\n")
endforeach()
file(GENERATE OUTPUT "${link_report}" CONTENT "${content}")
add_test(NAME arch.layering
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DLINK_REPORT=${link_report}
          -P "${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake")
set_tests_properties(arch.layering PROPERTIES LABELS arch)
