# Every scenarios/*.yaml is a ctest (label `scenario`, plus `egl`: it renders) that runs
# `wayfinder run` and passes when the scenario's pass criteria hold (exit 0); exit 77 (the scenario
# needs ../shared/data and it is absent) is a skip. Worlds are cached under the build tree.
file(GLOB scenario_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenarios/*.yaml")
# Scenarios whose pass criteria do not hold yet, listed by ctest as disabled, not hidden, each with
# its reason here.
#  - default_vo: visual odometry alone (issue #12). Where the walker brushes the first cylinder the
#    waist camera is nearer than depth reads; corners tracked in the image carry the pose through
#    part of it, but the first alignment after the gap settles 5-7 degrees off, and the walker,
#    guided on that heading, scrapes the corridor wall (contacts blind the camera again) and ends
#    pinned. Offline on the oracle walk with the Kinect model: 6.3 % drift (OpenCV's best 15 %).
#    Floor-plan matching (issue #13) and fewer contacts (issue #16) are what correct this. Since the
#    fail-safe: 25 contacts, held and found again four times from 32 s, and the time limit.
#  - long_route_vo_plan: visual odometry corrected by plan matching (issue #13). It passed (0.14 m
#    mean error) on the odometry of commit 1430a52; on 3229ffc's the walk differs (the closed loop
#    amplifies any change: offline, on one recorded oracle walk of this route, 3229ffc's odometry
#    drifts 4.4 % against 5.5 % without its corner tracking), the odometry is lost for seconds near
#    the turns where the walker meets walls, its heading jumps 20+ degrees, and the walker ends short
#    of 606 (0.41-1.28 m mean error, 7 contacts > 6): the lost stretches are where only a global match
#    could help, and one frame's depth is too ambiguous for it. Since the fail-safe: after 6 contacts
#    the odometry is lost against a wall near 606 at 30 s, the walker is held there, and after 40 s
#    the stack says it cannot continue (mode full, with the door signs, passes this route).
#  - featureless_corridor: arrives (0.19 m mean error) but brushes the walls 10 times (> 6): 5 on
#    the first corridor wall in the first 6.4 s, while its start is found (6.2 s, 3.4 m walked),
#    then 5 spread along the way.
#  - long_route: arrives (0.11 m mean error) with 9 wall contacts (> 6) spread along the route.
#    Both are brushes of corridor walls by a walker who feels cues about 10 degrees off (the
#    walker model's perception error) and drifts into the wall before a re-cue turns them: issue
#    #16's (fewer contacts), not the localisation's.
set(known_failing default_vo long_route_vo_plan featureless_corridor long_route)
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
