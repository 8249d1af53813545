// Writes the seed corpus for annotations_fuzz: small graphs in the CMU-Q format that reach each rule of
// the reader (door by edge, by name, none; verbatim repeats; scale; each kind of bad field), and copies
// the *.json graphs of a data folder when one is given and exists (../shared/data/floorplans_cmuq; its
// files are never committed). Usage: make_seeds DIR [DATA_DIR]
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz/seed_writer.h"

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv, "DATA_DIR");
  const std::string nodes =
      R"("nodes":[{"id":1,"name":"601","x":100,"y":150},{"id":2,"name":"602","x":300.5,"y":150},)"
      R"({"id":3,"name":"601_door","x":200,"y":150},{"id":3,"name":"601_door","x":200,"y":150},)"
      R"({"id":4,"name":"hallway","x":250,"y":60},{"id":5,"name":"602_door_2","x":320,"y":61},)"
      R"({"id":6,"name":"entrance_door","x":10,"y":10},{"id":7,"name":"10A","x":1e3,"y":0}])";
  const std::vector<std::string> good = {
      "{" + nodes + R"(,"edges":[{"id_1":3,"id_2":2},{"id_1":2,"id_2":3},{"id_1":3,"id_2":4},{"id_1":5,"id_2":4}]})",
      "{" + nodes + R"(,"edges":[{"id_1":5,"id_2":2},{"id_1":5,"id_2":7},{"id_1":6,"id_2":4}],"scale":[0.7717287488061128,1]})",
      "{" + nodes + R"(,"edges":[],"scale":[2,0.5]})",
      R"({"nodes":[{"id":0,"name":"hallway","x":0,"y":0}],"edges":[]})",
      R"({"edges":[{"id_2":2,"id_1":1}],"nodes":[{"y":5,"x":4,"name":"1_door","id":1},{"y":1,"x":2,"name":"1","id":2}]})",
  };
  for (const std::string& g : good) seeds.Write(g, ".json");
  const std::vector<std::string> bad = {
      "{" + nodes + R"(,"edges":"garbage"})",
      "{" + nodes + R"(,"edges":[{"id_1":3,"id_2":999}]})",
      "{" + nodes + R"(,"edges":[{"id_1":3,"id_2":3}]})",
      "{" + nodes + R"(,"edges":[{"id_1":3}]})",
      "{" + nodes + R"(,"edges":[],"scale":"abc"})",
      "{" + nodes + R"(,"edges":[],"scale":[1,-1]})",
      "{" + nodes + R"(,"edges":[],"scale":2})",
      "{" + nodes + R"(,"edges":[],"scale":[1,2,3]})",
      R"({"nodes":[{"id":1,"name":"a","x":1,"y":2},{"id":1,"name":"b","x":1,"y":2}],"edges":[]})",
      R"({"nodes":[{"id":4294967297,"name":"a","x":1e999,"y":2}],"edges":[]})",
      R"({"nodes":[{"id":1,"name":"","x":1,"y":2,"z":3}],"edges":[],"extra":null})",
      R"({"nodes":[],"edges":[]})",
      "[]",
      "{\"nodes\":[{\"id\":1,\"name\":\"\xff\",\"x\":1,\"y\":2}],\"edges\":[]}",
  };
  for (const std::string& g : bad) seeds.Write(g, ".json");
  if (seeds.data_dir()) {
    for (const auto& e : std::filesystem::directory_iterator(*seeds.data_dir())) {
      if (e.path().extension() == ".json") {
        std::filesystem::copy_file(e.path(), seeds.dir() / ("data_" + e.path().filename().string()));
      }
    }
  }
  return seeds.Finish();
}
