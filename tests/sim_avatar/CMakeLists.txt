wayfinder_test(NAME sim_avatar_test
  SOURCES avatar_test.cc
  LIBS wayfinder::sim)
wayfinder_test(NAME sim_avatar_render_test
  SOURCES avatar_render_test.cc
  LIBS wayfinder::sim
  LABELS egl)
