#include "worlds/annotations.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/strict_json.h"

namespace worlds {
namespace {

using nlohmann::json;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

bool IsRoomName(const std::string& s) {
  return !s.empty() && std::isdigit(static_cast<unsigned char>(s[0])) &&
         std::all_of(s.begin(), s.end(), [](char c) {
           return std::isdigit(static_cast<unsigned char>(c)) || std::isupper(static_cast<unsigned char>(c));
         });
}

// "1055_door_1" -> "1055"; "" when the prefix is not a room name ("entrance_door", "1055__door_2").
std::string RoomNamedByDoor(const std::string& door_name) {
  const std::string prefix = door_name.substr(0, door_name.find("_door"));
  return IsRoomName(prefix) ? prefix : std::string();
}

std::string OneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s.substr(0, 160);
}

}  // namespace

AnnotationKind AnnotationKindOf(const std::string& name) {
  if (name.find("_door") != std::string::npos) return AnnotationKind::kDoor;
  if (IsRoomName(name)) return AnnotationKind::kRoom;
  return AnnotationKind::kHallway;
}

int PlanAnnotations::Find(int id) const {
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

void PlanAnnotations::CheckInsideImage(int width, int height) const {
  for (const AnnotationNode& n : nodes) {
    if (!(n.px.x() >= 0 && n.px.x() <= width - 1 && n.px.y() >= 0 && n.px.y() <= height - 1)) {
      throw wf::InputError(source + ": nodes[" + std::to_string(n.json_index) + "] (\"" + n.name + "\") at (" +
                           Num(n.px.x()) + ", " + Num(n.px.y()) + ") px lies outside the " +
                           std::to_string(width) + "x" + std::to_string(height) + " image");
    }
  }
}

/* Parse in three passes: the top-level keys, the nodes (ids unique up to verbatim repeats), then the
   edges against the node ids. */
PlanAnnotations ParsePlanAnnotations(const std::string& text, const std::string& source) {
  const wf::StrictJson rd(source);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw wf::InputError(source + ": not valid JSON (" + OneLine(e.what()) + ")");
  }
  if (!j.is_object()) {
    throw wf::InputError(source + ": expected an object {\"nodes\": [...], \"edges\": [...]}");
  }
  for (const auto& [k, v] : j.items()) {
    if (k != "nodes" && k != "edges" && k != "scale") rd.Fail(k, "unknown key (expected nodes, edges, scale)");
  }
  PlanAnnotations a;
  a.source = source;
  if (!j.contains("nodes")) rd.Fail("nodes", "missing (expected [{\"id\", \"name\", \"x\", \"y\"}, ...])");
  if (!j.contains("edges")) rd.Fail("edges", "missing (expected [{\"id_1\", \"id_2\"}, ...], may be empty)");
  if (j.contains("scale")) {
    const json& s = j["scale"];
    if (!s.is_array() || s.size() != 2) rd.Fail("scale", "expected [a, b], two positive numbers");
    const Eigen::Vector2d v(rd.Number(s[0], "scale[0]"), rd.Number(s[1], "scale[1]"));
    for (int k = 0; k < 2; ++k) {
      if (!(v[k] > 0)) rd.Fail("scale[" + std::to_string(k) + "]", Num(v[k]) + ": must be > 0");
    }
    a.scale = v;
  }

  const json& nodes = rd.Array(j["nodes"], "nodes");
  if (nodes.empty()) rd.Fail("nodes", "empty (expected [{\"id\", \"name\", \"x\", \"y\"}, ...])");
  std::map<int, int> index_of_id;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const std::string at = "nodes[" + std::to_string(i) + "]";
    const json& n = nodes[i];
    rd.Keys(n, at, {"id", "name", "x", "y"});
    AnnotationNode node;
    node.id = rd.Int(n["id"], at + ".id");
    node.name = rd.String(n["name"], at + ".name");
    if (node.name.empty()) rd.Fail(at + ".name", "must not be empty");
    node.px = {rd.Number(n["x"], at + ".x"), rd.Number(n["y"], at + ".y")};
    node.kind = AnnotationKindOf(node.name);
    node.json_index = static_cast<int>(i);
    if (auto it = index_of_id.find(node.id); it != index_of_id.end()) {
      const AnnotationNode& first = a.nodes[it->second];
      if (first.name == node.name && first.px == node.px) {
        ++a.repeated_nodes;
        continue;
      }
      rd.Fail(at + ".id", std::to_string(node.id) + ": already used by nodes[" + std::to_string(first.json_index) +
                              "] (\"" + first.name + "\" at (" + Num(first.px.x()) + ", " + Num(first.px.y()) +
                              ")); node ids must be unique");
    }
    index_of_id.emplace(node.id, static_cast<int>(a.nodes.size()));
    a.nodes.push_back(std::move(node));
  }

  const json& edges = rd.Array(j["edges"], "edges");
  a.neighbours.resize(a.nodes.size());
  std::set<std::pair<int, int>> seen;
  for (size_t i = 0; i < edges.size(); ++i) {
    const std::string at = "edges[" + std::to_string(i) + "]";
    rd.Keys(edges[i], at, {"id_1", "id_2"});
    int ends[2];
    for (int k = 0; k < 2; ++k) {
      const std::string key = k == 0 ? "id_1" : "id_2";
      const int id = rd.Int(edges[i][key], at + "." + key);
      const auto it = index_of_id.find(id);
      if (it == index_of_id.end()) rd.Fail(at + "." + key, std::to_string(id) + ": no node with this id");
      ends[k] = it->second;
    }
    if (ends[0] == ends[1]) {
      rd.Fail(at, "id_1 = id_2 = " + std::to_string(a.nodes[ends[0]].id) + ": an edge joins two different nodes");
    }
    if (!seen.insert(std::minmax(ends[0], ends[1])).second) {
      ++a.repeated_edges;
      continue;
    }
    a.edges.emplace_back(ends[0], ends[1]);
    a.neighbours[ends[0]].push_back(ends[1]);
    a.neighbours[ends[1]].push_back(ends[0]);
  }
  return a;
}

PlanAnnotations ReadPlanAnnotations(const std::filesystem::path& path) {
  return ParsePlanAnnotations(wf::ReadWholeFile(path), path.string());
}

std::vector<DoorAssignment> AssignDoors(const PlanAnnotations& a) {
  std::vector<DoorAssignment> out;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    const AnnotationNode& door = a.nodes[i];
    if (door.kind != AnnotationKind::kDoor) continue;
    DoorAssignment d;
    d.door = static_cast<int>(i);
    const std::string named = RoomNamedByDoor(door.name);
    std::vector<int> rooms;
    if (i < a.neighbours.size()) {
      for (int k : a.neighbours[i]) {
        if (a.nodes[k].kind == AnnotationKind::kRoom) rooms.push_back(k);
      }
    }
    if (!rooms.empty()) {
      // Several joined rooms: the named one, else the nearest (ties: the first edge).
      int best = rooms.front();
      for (int k : rooms) {
        if (a.nodes[k].name == named) {
          best = k;
          break;
        }
        if ((a.nodes[k].px - door.px).norm() < (a.nodes[best].px - door.px).norm()) best = k;
      }
      d.room_node = best;
      d.room = a.nodes[best].name;
      d.by = DoorAssignment::By::kEdge;
      d.name_disagrees = !named.empty() && named != d.room;
    } else if (!named.empty()) {
      d.room = named;
      d.by = DoorAssignment::By::kName;
      for (size_t k = 0; k < a.nodes.size(); ++k) {
        if (a.nodes[k].kind == AnnotationKind::kRoom && a.nodes[k].name == named) {
          d.room_node = static_cast<int>(k);
          break;
        }
      }
    }
    out.push_back(d);
  }
  return out;
}

std::string AnnotationsSummary(const PlanAnnotations& a) {
  int doors = 0, rooms = 0, hallway = 0, isolated = 0;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    switch (a.nodes[i].kind) {
      case AnnotationKind::kDoor: ++doors; break;
      case AnnotationKind::kRoom: ++rooms; break;
      case AnnotationKind::kHallway: ++hallway; break;
    }
    if (i >= a.neighbours.size() || a.neighbours[i].empty()) ++isolated;
  }
  int by_edge = 0, unlike_name = 0, by_name = 0, none = 0;
  for (const DoorAssignment& d : AssignDoors(a)) {
    by_edge += d.by == DoorAssignment::By::kEdge;
    unlike_name += d.name_disagrees;
    by_name += d.by == DoorAssignment::By::kName;
    none += d.by == DoorAssignment::By::kNone;
  }
  std::ostringstream s;
  s << "annotations " << std::filesystem::path(a.source).filename().string() << ": " << a.nodes.size()
    << " nodes (" << doors << " doors, " << rooms << " rooms, " << hallway << " hallway";
  if (a.repeated_nodes) s << "; " << a.repeated_nodes << " repeated verbatim, dropped";
  s << "), " << a.edges.size() << " edges";
  if (a.repeated_edges) s << " (" << a.repeated_edges << " repeated, dropped)";
  s << ", " << isolated << " nodes without edges; doors: " << by_edge << " by edge";
  if (unlike_name) s << " (" << unlike_name << " unlike its name)";
  s << ", " << by_name << " by name, " << none << " serving no room";
  if (a.scale) s << "; scale [" << Num(a.scale->x()) << ", " << Num(a.scale->y()) << "] (meaning undocumented, not used)";
  return s.str();
}

}  // namespace worlds
