wayfinder_test(NAME common_test
  SOURCES strict_json_test.cc num_test.cc
  LIBS wayfinder::common nlohmann_json::nlohmann_json Eigen3::Eigen)
