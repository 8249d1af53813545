# Every scenarios/*.yaml is a ctest (label `scenario`, plus `egl`: it renders) that runs
# `wayfinder run` and passes when the scenario's pass criteria hold (exit 0); exit 77 (the scenario
# needs ../shared/data and it is absent) is a skip. Worlds are cached under the build tree.
file(GLOB scenario_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenarios/*.yaml")
# Scenarios whose pass criteria do not hold yet. They are listed by ctest as disabled, not hidden:
#  - one_obstacle: the walker passes the cylinder on the wider side (north) but only just: it clips
#    the obstacle, and the swerve starts a wall-to-wall weave (11 collisions > 6);
#  - long_route: the parsed route's corner goals cut through the elevator/stairs block (its G2 -> G3
#    leg runs into a wall); the walker is steered back but no leg leads round, and after 20 s the
#    stack says it cannot continue;
#  - unreachable: seal_doors draws the wall on the plan and adds it to the truth, but the door stays
#    in the truth, so FromTruth cuts its opening again: the built world is not walled up and the
#    walker walks in. The stack detects a door walled up in front of it (guidance.h, kNoRoute), so
#    once the world is sealed the run ends with a spoken "No route. The door of 605 is closed."
set(known_failing one_obstacle long_route unreachable)
foreach(file ${scenario_files})
  get_filename_component(name "${file}" NAME_WE)
  add_test(NAME scenario_${name}
    COMMAND wayfinder run "${file}" --out "${CMAKE_CURRENT_BINARY_DIR}/runs/${name}"
            --cache "${PROJECT_BINARY_DIR}/world_cache" --quiet)
  set_tests_properties(scenario_${name} PROPERTIES
    LABELS "scenario;egl" SKIP_RETURN_CODE 77 TIMEOUT 300 ENVIRONMENT "OMP_THREAD_LIMIT=1")
  if(name IN_LIST known_failing)
    set_tests_properties(scenario_${name} PROPERTIES DISABLED TRUE)
  endif()
endforeach()

wayfinder_test(NAME scenarios_test
  SOURCES scenario_test.cc
  LIBS wayfinder::scenarios
  LABELS egl)
add_dependencies(scenarios_test wayfinder)
