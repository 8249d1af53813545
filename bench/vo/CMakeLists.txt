wayfinder_bench(NAME vo_bench SOURCES vo_bench.cc
  LIBS wayfinder::navstack wayfinder::sensors wayfinder::scenarios nlohmann_json::nlohmann_json)
