wayfinder_test(NAME belt_model_test
  SOURCES belt_geometry_test.cc cue_policy_test.cc cue_perception_test.cc
  LIBS wayfinder::belt_model)
