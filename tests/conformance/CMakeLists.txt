# Every RgbdSource passes the same suite (conformance_checks.cc); each test file instantiates it.
wayfinder_test(NAME conformance_log_test
  SOURCES conformance_checks.cc log_sources_test.cc
  LIBS wayfinder::sensors
  LABELS data)
wayfinder_test(NAME conformance_sim_test
  SOURCES conformance_checks.cc sim_sources_test.cc
  LIBS wayfinder::sensors wayfinder::sim
  LABELS egl)
