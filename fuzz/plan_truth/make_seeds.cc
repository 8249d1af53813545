// Writes the seed corpus for plan_truth_fuzz: the truths of small generated plans (each layout, one in
// snapshot mode so H_snapshot_plan is set), a hand-made two-room truth with every optional field, and
// typical broken variants. Usage: make_seeds DIR
#include <string>

#include "fuzz/seed_writer.h"
#include "worlds/plan_generator.h"
#include "worlds/plan_truth.h"

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv);
  const auto write = [&](const std::string& text) { seeds.Write(text, ".json"); };
  for (const char* layout : {"double", "L", "T", "loop"}) {
    worlds::PlanGeneratorOptions o;
    o.seed = 3;
    o.layout = layout;
    o.rooms = 10;
    o.snapshot = std::string(layout) == "L";
    write(worlds::PlanTruthToJson(worlds::GeneratePlan(o).truth));
  }
  worlds::PlanTruth t;
  t.image_width = 400;
  t.image_height = 300;
  t.scale_m_per_px = 0.02;
  t.layout = "double";
  t.wall_style = "solid";
  t.seed = 7;
  t.walls = {{{20, 20}, {380, 20}, 6}, {{20, 150}, {180, 150}, 4}};
  t.doors = {{1, {180, 150}, {220, 150}, 40, worlds::SwingSide::kRight, false, "601", {200, 170},
              worlds::DoorOpening::kIntoCorridor},
             {2, {20, 100}, {20, 140}, 40, worlds::SwingSide::kLeft, true, "", {40, 120}, worlds::DoorOpening::kSliding}};
  t.rooms = {{"601", {{20, 20}, {200, 20}, {200, 150}, {20, 150}}, {100, 80}, 1}};
  t.corridors = {{{20, 150}, {380, 150}, {380, 280}, {20, 280}}};
  t.graph_nodes = {{1, "anchor", "601", {200, 170}}, {2, "junction", "", {300, 200}}};
  t.graph_edges = {{1, 2, 111.8}};
  t.landmarks = {{"EXIT", "EXIT", {40, 120}, 2}, {"MEN", "MEN", {300, 250}, -1}};
  t.H_snapshot_plan = Eigen::Matrix3d::Identity();
  const std::string small = worlds::PlanTruthToJson(t);
  write(small);
  t.H_snapshot_plan.reset();
  write(worlds::PlanTruthToJson(t));
  // Broken variants of the small truth, one field each.
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = small;
    if (const size_t at = s.find(from); at != std::string::npos) s.replace(at, from.size(), to);
    write(s);
  };
  replace("\"scale_m_per_px\": 0.02", "\"scale_m_per_px\": 1e999");
  replace("\"scale_m_per_px\": 0.02", "\"scale_m_per_px\": -1");
  replace("\"door_id\": 1", "\"door_id\": 9");
  replace("\"swing\": \"right\"", "\"swing\": \"up\"");
  replace("\"opening\": \"sliding\"", "\"opening\": \"open\"");
  replace("\"layout\": \"double\"", "\"layout\": 5");
  replace("\"seed\": 7", "\"seed\": 99999999999999999999");
  replace("\"width\": 400", "\"width\": 0");
  write(small.substr(0, small.size() / 2));
  return seeds.Finish();
}
