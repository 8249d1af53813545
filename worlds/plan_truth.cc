#include "worlds/plan_truth.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/strict_json.h"

namespace worlds {
namespace {

using nlohmann::json;

json Point(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

json PointWithMetres(const PlanTruth& t, const Eigen::Vector2d& p) { return Point(t.PixelToWorld(p)); }

json Polygon(const std::vector<Eigen::Vector2d>& poly) {
  json out = json::array();
  for (const auto& p : poly) out.push_back(Point(p));
  return out;
}

const char* SwingName(SwingSide s) { return s == SwingSide::kLeft ? "left" : "right"; }

const char* OpeningName(DoorOpening o) {
  switch (o) {
    case DoorOpening::kIntoRoom: return "into_room";
    case DoorOpening::kIntoCorridor: return "into_corridor";
    case DoorOpening::kSliding: return "sliding";
  }
  return "into_room";
}

}  // namespace

Eigen::Vector2d PlanTruth::PixelToWorld(const Eigen::Vector2d& px) const {
  return {px.x() * scale_m_per_px, (image_height - 1 - px.y()) * scale_m_per_px};
}

Eigen::Vector2d PlanTruth::WorldToPixel(const Eigen::Vector2d& xy_m) const {
  return {xy_m.x() / scale_m_per_px, image_height - 1 - xy_m.y() / scale_m_per_px};
}

const Room* PlanTruth::FindRoom(const std::string& label) const {
  for (const Room& r : rooms) {
    if (r.label == label) return &r;
  }
  return nullptr;
}

const Door* PlanTruth::FindDoor(int id) const {
  for (const Door& d : doors) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

void PlanTruth::Validate(const std::string& what) const {
  auto fail = [&](const std::string& field, const std::string& expected) {
    throw wf::InputError(what + "." + field + ": " + expected);
  };
  if (image_width < 1 || image_height < 1) fail("image", "width and height must be >= 1");
  if (!(scale_m_per_px > 0.0)) fail("scale_m_per_px", "must be > 0");
  for (size_t i = 0; i < rooms.size(); ++i) {
    const Room& r = rooms[i];
    const std::string at = "rooms[" + std::to_string(i) + "]";
    if (r.label.empty()) fail(at + ".label", "must not be empty");
    if (r.polygon_px.size() < 3) fail(at + ".polygon_px", "needs at least 3 points");
    if (r.door_id >= 0 && !FindDoor(r.door_id)) {
      fail(at + ".door_id", std::to_string(r.door_id) + " is not a door id");
    }
  }
  for (size_t i = 0; i < doors.size(); ++i) {
    const Door& d = doors[i];
    if (!d.room.empty() && !FindRoom(d.room)) {
      fail("doors[" + std::to_string(i) + "].room", "\"" + d.room + "\" is not a room label");
    }
  }
  for (size_t i = 0; i < landmarks.size(); ++i) {
    if (landmarks[i].door_id >= 0 && !FindDoor(landmarks[i].door_id)) {
      fail("landmarks[" + std::to_string(i) + "].door_id",
           std::to_string(landmarks[i].door_id) + " is not a door id");
    }
  }
  for (size_t i = 0; i < graph_edges.size(); ++i) {
    const GraphEdge& e = graph_edges[i];
    auto has = [&](int id) {
      for (const GraphNode& n : graph_nodes) {
        if (n.id == id) return true;
      }
      return false;
    };
    if (!has(e.a) || !has(e.b)) fail("graph.edges[" + std::to_string(i) + "]", "unknown node id");
  }
}

std::string PlanTruthToJson(const PlanTruth& t) {
  json j;
  j["image"] = {{"width", t.image_width}, {"height", t.image_height}};
  j["scale_m_per_px"] = t.scale_m_per_px;
  j["frame"] = "pixels: u right, v down; metres: x = u*s, y = (height-1-v)*s, z up";
  j["layout"] = t.layout;
  j["wall_style"] = t.wall_style;
  j["seed"] = t.seed;
  json walls = json::array();
  for (const WallSegment& w : t.walls) {
    walls.push_back({{"p0_px", Point(w.p0_px)},
                     {"p1_px", Point(w.p1_px)},
                     {"thickness_px", w.thickness_px},
                     {"p0_m", PointWithMetres(t, w.p0_px)},
                     {"p1_m", PointWithMetres(t, w.p1_px)},
                     {"thickness_m", w.thickness_px * t.scale_m_per_px}});
  }
  j["walls"] = walls;
  json doors = json::array();
  for (const Door& d : t.doors) {
    doors.push_back({{"id", d.id},
                     {"hinge_px", Point(d.hinge_px)},
                     {"latch_px", Point(d.latch_px)},
                     {"width_px", d.width_px},
                     {"width_m", d.width_px * t.scale_m_per_px},
                     {"swing", SwingName(d.swing)},
                     {"double_leaf", d.double_leaf},
                     {"room", d.room},
                     {"anchor_px", Point(d.anchor_px)},
                     {"anchor_m", PointWithMetres(t, d.anchor_px)},
                     {"opening", OpeningName(d.opening)}});
  }
  j["doors"] = doors;
  json rooms = json::array();
  for (const Room& r : t.rooms) {
    rooms.push_back({{"label", r.label},
                     {"polygon_px", Polygon(r.polygon_px)},
                     {"label_px", Point(r.label_px)},
                     {"door_id", r.door_id}});
  }
  j["rooms"] = rooms;
  json corridors = json::array();
  for (const auto& c : t.corridors) corridors.push_back(Polygon(c));
  j["corridors"] = corridors;
  json nodes = json::array();
  for (const GraphNode& n : t.graph_nodes) {
    nodes.push_back({{"id", n.id}, {"kind", n.kind}, {"label", n.label}, {"px", Point(n.px)},
                     {"m", PointWithMetres(t, n.px)}});
  }
  json edges = json::array();
  for (const GraphEdge& e : t.graph_edges) {
    edges.push_back({{"a", e.a}, {"b", e.b}, {"length_px", e.length_px},
                     {"length_m", e.length_px * t.scale_m_per_px}});
  }
  j["graph"] = {{"nodes", nodes}, {"edges", edges}};
  json landmarks = json::array();
  for (const Landmark& l : t.landmarks) {
    landmarks.push_back({{"kind", l.kind}, {"label", l.label}, {"px", Point(l.px)},
                         {"m", PointWithMetres(t, l.px)}, {"door_id", l.door_id}});
  }
  j["landmarks"] = landmarks;
  if (t.H_snapshot_plan) {
    json h = json::array();
    for (int r = 0; r < 3; ++r) h.push_back({(*t.H_snapshot_plan)(r, 0), (*t.H_snapshot_plan)(r, 1), (*t.H_snapshot_plan)(r, 2)});
    j["H_snapshot_plan"] = h;
  } else {
    j["H_snapshot_plan"] = nullptr;
  }
  return j.dump(1) + "\n";
}

PlanTruth PlanTruthFromJson(const std::string& text, const std::string& source_name) {
  const wf::StrictJson rd(source_name);
  json j;
  // Any nlohmann exception: a number too large for a double is out_of_range, not a parse_error.
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw wf::InputError(source_name + ": not valid JSON: " + what);
  }
  rd.Keys(j, "",
               {"image", "scale_m_per_px", "layout", "wall_style", "seed", "walls", "doors", "rooms",
                "corridors", "graph", "landmarks"},
               {"frame", "H_snapshot_plan"});
  PlanTruth t;
  const json& image = j["image"];
  rd.Keys(image, "image", {"width", "height"});
  t.image_width = rd.Int(image["width"], "image.width");
  t.image_height = rd.Int(image["height"], "image.height");
  t.scale_m_per_px = rd.Number(j["scale_m_per_px"], "scale_m_per_px");
  t.layout = rd.String(j["layout"], "layout");
  t.wall_style = rd.String(j["wall_style"], "wall_style");
  t.seed = static_cast<unsigned>(rd.Int(j["seed"], "seed"));

  const json& walls = rd.Array(j, "", "walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const std::string at = "walls[" + std::to_string(i) + "]";
    rd.Keys(walls[i], at, {"p0_px", "p1_px", "thickness_px"}, {"p0_m", "p1_m", "thickness_m"});
    t.walls.push_back({rd.Point(walls[i]["p0_px"], at + ".p0_px"), rd.Point(walls[i]["p1_px"], at + ".p1_px"),
                       rd.Number(walls[i]["thickness_px"], at + ".thickness_px")});
  }
  const json& doors = rd.Array(j, "", "doors");
  for (size_t i = 0; i < doors.size(); ++i) {
    const std::string at = "doors[" + std::to_string(i) + "]";
    const json& d = doors[i];
    rd.Keys(d, at, {"id", "hinge_px", "latch_px", "width_px", "swing", "double_leaf", "room", "anchor_px"},
                 {"width_m", "anchor_m", "opening"});
    Door door;
    door.id = rd.Int(d["id"], at + ".id");
    door.hinge_px = rd.Point(d["hinge_px"], at + ".hinge_px");
    door.latch_px = rd.Point(d["latch_px"], at + ".latch_px");
    door.width_px = rd.Number(d["width_px"], at + ".width_px");
    const std::string swing = rd.String(d["swing"], at + ".swing");
    if (swing != "left" && swing != "right") rd.Fail(at + ".swing", "expected \"left\" or \"right\"");
    door.swing = swing == "left" ? SwingSide::kLeft : SwingSide::kRight;
    door.double_leaf = rd.Bool(d["double_leaf"], at + ".double_leaf");
    door.room = rd.String(d["room"], at + ".room");
    door.anchor_px = rd.Point(d["anchor_px"], at + ".anchor_px");
    if (d.contains("opening")) {
      const std::string opening = rd.String(d["opening"], at + ".opening");
      if (opening == "into_room") {
        door.opening = DoorOpening::kIntoRoom;
      } else if (opening == "into_corridor") {
        door.opening = DoorOpening::kIntoCorridor;
      } else if (opening == "sliding") {
        door.opening = DoorOpening::kSliding;
      } else {
        rd.Fail(at + ".opening", "expected \"into_room\", \"into_corridor\" or \"sliding\"");
      }
    }
    t.doors.push_back(door);
  }
  const json& rooms = rd.Array(j, "", "rooms");
  for (size_t i = 0; i < rooms.size(); ++i) {
    const std::string at = "rooms[" + std::to_string(i) + "]";
    const json& r = rooms[i];
    rd.Keys(r, at, {"label", "polygon_px", "label_px", "door_id"});
    t.rooms.push_back({rd.String(r["label"], at + ".label"), rd.Polygon(r["polygon_px"], at + ".polygon_px"),
                       rd.Point(r["label_px"], at + ".label_px"), rd.Int(r["door_id"], at + ".door_id")});
  }
  const json& corridors = rd.Array(j, "", "corridors");
  for (size_t i = 0; i < corridors.size(); ++i) {
    t.corridors.push_back(rd.Polygon(corridors[i], "corridors[" + std::to_string(i) + "]"));
  }
  const json& graph = j["graph"];
  rd.Keys(graph, "graph", {"nodes", "edges"});
  const json& nodes = rd.Array(graph, "graph", "nodes");
  for (size_t i = 0; i < nodes.size(); ++i) {
    const std::string at = "graph.nodes[" + std::to_string(i) + "]";
    rd.Keys(nodes[i], at, {"id", "kind", "label", "px"}, {"m"});
    t.graph_nodes.push_back({rd.Int(nodes[i]["id"], at + ".id"), rd.String(nodes[i]["kind"], at + ".kind"),
                             rd.String(nodes[i]["label"], at + ".label"), rd.Point(nodes[i]["px"], at + ".px")});
  }
  const json& edges = rd.Array(graph, "graph", "edges");
  for (size_t i = 0; i < edges.size(); ++i) {
    const std::string at = "graph.edges[" + std::to_string(i) + "]";
    rd.Keys(edges[i], at, {"a", "b", "length_px"}, {"length_m"});
    t.graph_edges.push_back({rd.Int(edges[i]["a"], at + ".a"), rd.Int(edges[i]["b"], at + ".b"),
                             rd.Number(edges[i]["length_px"], at + ".length_px")});
  }
  const json& landmarks = rd.Array(j, "", "landmarks");
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const std::string at = "landmarks[" + std::to_string(i) + "]";
    rd.Keys(landmarks[i], at, {"kind", "label", "px"}, {"m", "door_id"});
    Landmark landmark{rd.String(landmarks[i]["kind"], at + ".kind"),
                      rd.String(landmarks[i]["label"], at + ".label"),
                      rd.Point(landmarks[i]["px"], at + ".px")};
    if (landmarks[i].contains("door_id")) landmark.door_id = rd.Int(landmarks[i]["door_id"], at + ".door_id");
    t.landmarks.push_back(landmark);
  }
  if (j.contains("H_snapshot_plan") && !j["H_snapshot_plan"].is_null()) {
    const json& h = j["H_snapshot_plan"];
    if (!h.is_array() || h.size() != 3) rd.Fail("H_snapshot_plan", "expected a 3x3 matrix");
    Eigen::Matrix3d H;
    for (int r = 0; r < 3; ++r) {
      if (!h[r].is_array() || h[r].size() != 3) rd.Fail("H_snapshot_plan", "expected a 3x3 matrix");
      for (int c = 0; c < 3; ++c) H(r, c) = rd.Number(h[r][c], "H_snapshot_plan");
    }
    t.H_snapshot_plan = H;
  }
  t.Validate(source_name);
  return t;
}

void WritePlanTruth(const std::filesystem::path& path, const PlanTruth& truth) {
  wf::WriteFileAtomically(path, PlanTruthToJson(truth));
}

PlanTruth ReadPlanTruth(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": cannot read plan truth");
  std::stringstream ss;
  ss << in.rdbuf();
  return PlanTruthFromJson(ss.str(), path.string());
}

}  // namespace worlds
