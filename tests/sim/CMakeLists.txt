wayfinder_test(NAME sim_render_test
  SOURCES rgbd_renderer_test.cc mujoco_model_test.cc
  LIBS wayfinder::sim
  LABELS egl)
