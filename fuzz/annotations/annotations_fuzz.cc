// libFuzzer target for the real-plan annotations reader (worlds/annotations.h).
//
// Besides "no crash, no out-of-bounds access, no UB" (ASan, UBSan), on every input:
//  - the reader either returns or throws wf::InputError, never any other exception;
//  - what it returns keeps its contract: node ids unique, names not empty, coordinates finite, every
//    edge joins two distinct existing nodes once, neighbours symmetric and matching the edges;
//  - the inside-image check and the door assignment hold up: each door assignment names a door node
//    and, if any, a room node; the summary is one line;
//  - writing the result back as annotations JSON and reading that gives the same nodes and edges with
//    nothing repeated (the reader's output is a fixed point).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "worlds/annotations.h"

namespace {

using fuzz::Check;

void CheckContract(const worlds::PlanAnnotations& a) {
  Check(!a.nodes.empty(), "nodes not empty");
  std::set<int> ids;
  for (const auto& n : a.nodes) {
    Check(ids.insert(n.id).second, "node ids unique");
    Check(!n.name.empty(), "names not empty");
    Check(std::isfinite(n.px.x()) && std::isfinite(n.px.y()), "coordinates finite");
    Check(n.kind == worlds::AnnotationKindOf(n.name), "kind from name");
  }
  Check(a.neighbours.size() == a.nodes.size(), "a neighbour list per node");
  std::set<std::pair<int, int>> edges;
  size_t degree_sum = 0;
  for (const auto& [u, v] : a.edges) {
    Check(u >= 0 && v >= 0 && u < static_cast<int>(a.nodes.size()) && v < static_cast<int>(a.nodes.size()),
          "edge ends are nodes");
    Check(u != v, "edge ends distinct");
    Check(edges.insert(std::minmax(u, v)).second, "edges unique");
  }
  for (size_t i = 0; i < a.neighbours.size(); ++i) {
    degree_sum += a.neighbours[i].size();
    for (int k : a.neighbours[i]) {
      Check(edges.count(std::minmax(static_cast<int>(i), k)) == 1, "neighbours match edges");
    }
  }
  Check(degree_sum == 2 * a.edges.size(), "neighbour lists hold each edge twice");
  if (a.scale) Check(a.scale->allFinite() && a.scale->minCoeff() > 0, "scale positive");
  for (const auto& d : worlds::AssignDoors(a)) {
    Check(d.door >= 0 && d.door < static_cast<int>(a.nodes.size()) &&
              a.nodes[d.door].kind == worlds::AnnotationKind::kDoor,
          "assignment names a door node");
    Check(d.room_node < 0 || a.nodes[d.room_node].kind == worlds::AnnotationKind::kRoom,
          "assignment names a room node");
    Check(d.room_node < 0 || d.room == a.nodes[d.room_node].name, "room label is the room node's");
    Check(d.by != worlds::DoorAssignment::By::kNone || d.room.empty(), "no room when none assigned");
  }
  Check(worlds::AnnotationsSummary(a).find('\n') == std::string::npos, "summary is one line");
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{5000, 5000}}) {
    try {
      a.CheckInsideImage(w, h);
      for (const auto& n : a.nodes) Check(n.px.x() >= 0 && n.px.x() <= w - 1 && n.px.y() >= 0 && n.px.y() <= h - 1, "inside");
    } catch (const wf::InputError& e) {
      Check(std::string(e.what()).find('\n') == std::string::npos, "one-line error");
    }
  }
}

std::string WriteBack(const worlds::PlanAnnotations& a) {
  nlohmann::json nodes = nlohmann::json::array(), edges = nlohmann::json::array();
  for (const auto& n : a.nodes) nodes.push_back({{"id", n.id}, {"name", n.name}, {"x", n.px.x()}, {"y", n.px.y()}});
  for (const auto& [u, v] : a.edges) edges.push_back({{"id_1", a.nodes[u].id}, {"id_2", a.nodes[v].id}});
  nlohmann::json j = {{"nodes", nodes}, {"edges", edges}};
  if (a.scale) j["scale"] = {a.scale->x(), a.scale->y()};
  return j.dump();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  worlds::PlanAnnotations a;
  try {
    a = worlds::ParsePlanAnnotations(text, "fuzz.json");
  } catch (const wf::InputError& e) {
    Check(std::string(e.what()).rfind("fuzz.json: ", 0) == 0, "errors name the file");
    Check(std::string(e.what()).find('\n') == std::string::npos, "one-line error");
    return 0;
  }
  CheckContract(a);
  worlds::PlanAnnotations b;
  try {
    b = worlds::ParsePlanAnnotations(WriteBack(a), "again.json");
  } catch (const wf::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    Check(false, "written-back annotations read again");
  }
  Check(b.repeated_nodes == 0 && b.repeated_edges == 0, "nothing repeated after write-back");
  Check(b.nodes.size() == a.nodes.size() && b.edges == a.edges && b.scale == a.scale, "same graph after write-back");
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    Check(a.nodes[i].id == b.nodes[i].id && a.nodes[i].name == b.nodes[i].name && a.nodes[i].px == b.nodes[i].px,
          "same nodes after write-back");
  }
  return 0;
}
