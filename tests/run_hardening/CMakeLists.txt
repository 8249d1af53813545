# Issue #19's defects of `wayfinder run` and the scenario loader, each reproduced from outside (the
# CLI as a child process) or at the unit that broke; plus the tunables table (scenarios/tunables.h).
wayfinder_test(NAME run_hardening_test
  SOURCES run_hardening_test.cc
  LIBS wayfinder::scenarios nlohmann_json::nlohmann_json
  LABELS egl)
add_dependencies(run_hardening_test wayfinder)
wayfinder_test(NAME sim_stall_test
  SOURCES sim_stall_test.cc
  LIBS wayfinder::sim)
