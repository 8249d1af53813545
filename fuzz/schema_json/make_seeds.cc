// Writes the seed corpus for schema_json_fuzz: schemas as SchemaToJson writes them (a hand-made one
// with every node kind, a larger seeded one, an empty one) and typical broken files. Usage:
// make_seeds DIR
#include <random>
#include <string>

#include "fuzz/seed_writer.h"
#include "navstack/schema.h"

using navstack::NodeKind;

namespace {

navstack::Schema HandSchema() {
  navstack::Schema::Parts p;
  p.image_width = 100;
  p.image_height = 80;
  p.scale_m_per_px = 0.1;
  p.rooms = {{"A", {0, 0}, Eigen::Vector2d(0, 10), Eigen::Vector2d(0, 20)},
             {"B", {60, 50}, Eigen::Vector2d(50, 50), std::nullopt},
             {"1013", {20, 70}, std::nullopt, std::nullopt}};
  p.landmarks = {{"EXIT", "EXIT", {-5, 55}}, {"STAIRS", "Stairs", {90, 5}}};
  p.nodes = {{0, NodeKind::kRoom, "A", {0, 0}},      {1, NodeKind::kDoor, "A", {0, 10}},
             {2, NodeKind::kHallway, "A", {0, 20}},  {3, NodeKind::kHallway, "", {0, 50}},
             {4, NodeKind::kHallway, "B", {40, 50}}, {5, NodeKind::kDoor, "B", {50, 50}},
             {6, NodeKind::kRoom, "B", {60, 50}},    {7, NodeKind::kLandmark, "EXIT", {-5, 55}}};
  p.edges = {{0, 1, 10},
             {1, 2, 10},
             {2, 3, 30},
             {3, 4, 40},
             {4, 5, 10},
             {5, 6, 10},
             {3, 7, 7.0710678118654755}};
  return navstack::Schema::Build(p, "seed");
}

navstack::Schema SeededSchema(unsigned seed, int rooms) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 2000);
  navstack::Schema::Parts p;
  p.image_width = 2000;
  p.image_height = 1500;
  for (int i = 0; i < rooms; ++i) {
    const std::string label = std::to_string(1001 + i);
    const Eigen::Vector2d at(u(rng), u(rng));
    p.rooms.push_back({label, at, at + Eigen::Vector2d(0, 12.5), at + Eigen::Vector2d(0, 30.25)});
    const int base = static_cast<int>(p.nodes.size());
    p.nodes.push_back({base, NodeKind::kRoom, label, at});
    p.nodes.push_back({base + 1, NodeKind::kDoor, label, at + Eigen::Vector2d(0, 12.5)});
    p.nodes.push_back({base + 2, NodeKind::kHallway, label, at + Eigen::Vector2d(0, 30.25)});
    p.edges.push_back({base, base + 1, 12.5});
    p.edges.push_back({base + 1, base + 2, 17.75});
    if (i > 0) p.edges.push_back({base - 1, base + 2, (p.nodes[base - 1].px - at).norm()});
  }
  return navstack::Schema::Build(p, "seed");
}

}  // namespace

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv);
  const std::string hand = navstack::SchemaToJson(HandSchema());
  seeds.Write(hand);
  seeds.Write(navstack::SchemaToJson(SeededSchema(7, 12)));
  navstack::Schema::Parts empty;
  empty.image_width = empty.image_height = 1;
  seeds.Write(navstack::SchemaToJson(navstack::Schema::Build(empty, "seed")));
  // Broken ones: the failures the reader names.
  seeds.Write(hand.substr(0, hand.size() / 2));
  auto replaced = [&](const std::string& what, const std::string& with) {
    std::string s = hand;
    s.replace(s.find(what), what.size(), with);
    seeds.Write(s);
  };
  replaced("\"rooms\"", "\"roomz\"");
  replaced("\"edges\": [", "\"edges\": [[0, 99, 1.0],");
  replaced("\"scale_m_per_px\": 0.1", "\"scale_m_per_px\": -1");
  replaced("\"width\": 100", "\"width\": 4294967397");
  replaced("\"scale_m_per_px\": 0.1", "\"scale_m_per_px\": 1e999");
  replaced("\"kind\": \"door\"", "\"kind\": \"window\"");
  replaced("\"id\": 1", "\"id\": 1.5");
  seeds.Write("[]");
  seeds.Write("{\"image\": {\"width\": 1, \"height\": 1}}");
  return seeds.Finish();
}
