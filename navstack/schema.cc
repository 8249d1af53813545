#include "navstack/schema.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/strict_json.h"

namespace navstack {
namespace {

using nlohmann::json;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

json Px(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }
json OptPx(const std::optional<Eigen::Vector2d>& p) { return p ? Px(*p) : json(nullptr); }

}  // namespace

const char* NodeKindName(NodeKind kind) {
  switch (kind) {
    case NodeKind::kRoom: return "room";
    case NodeKind::kDoor: return "door";
    case NodeKind::kHallway: return "hallway";
    case NodeKind::kLandmark: return "landmark";
  }
  return "?";
}

Schema Schema::Build(Parts parts, const std::string& source) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw wf::InputError(source + ": " + field + ": " + what);
  };
  if (parts.image_width <= 0 || parts.image_height <= 0) fail("image", "width and height must be > 0");
  if (!(parts.scale_m_per_px >= 0.0)) fail("scale_m_per_px", "must be > 0 or null");
  std::set<std::string> labels;
  for (size_t i = 0; i < parts.rooms.size(); ++i) {
    if (parts.rooms[i].label.empty()) fail("rooms[" + std::to_string(i) + "].label", "empty");
    if (!labels.insert(parts.rooms[i].label).second) {
      fail("rooms[" + std::to_string(i) + "].label", "duplicate label \"" + parts.rooms[i].label + "\"");
    }
  }
  const int n = static_cast<int>(parts.nodes.size());
  for (int i = 0; i < n; ++i) {
    if (parts.nodes[i].id != i) {
      fail("graph.nodes[" + std::to_string(i) + "].id", "must equal its index " + std::to_string(i));
    }
  }
  Schema s;
  s.adjacency_.resize(n);
  for (size_t i = 0; i < parts.edges.size(); ++i) {
    const SchemaEdge& e = parts.edges[i];
    const std::string field = "graph.edges[" + std::to_string(i) + "]";
    if (e.a < 0 || e.a >= n || e.b < 0 || e.b >= n) fail(field, "names a node id that does not exist");
    if (!(e.length_px >= 0.0)) fail(field, "length_px must be >= 0");
    s.adjacency_[e.a].push_back({e.b, e.length_px});
    s.adjacency_[e.b].push_back({e.a, e.length_px});
  }
  s.p_ = std::move(parts);
  return s;
}

const SchemaRoom* Schema::FindRoom(const std::string& label) const {
  for (const SchemaRoom& r : p_.rooms) {
    if (r.label == label) return &r;
  }
  return nullptr;
}

int Schema::FindNode(const std::string& label) const {
  const std::vector<int> found = FindNodes(label);
  return found.empty() ? -1 : found.front();
}

std::vector<int> Schema::FindNodes(const std::string& label) const {
  for (const SchemaNode& n : p_.nodes) {
    if (n.kind == NodeKind::kRoom && n.label == label) return {n.id};
  }
  const std::string l = Lower(label);
  std::vector<int> out;
  for (const SchemaNode& n : p_.nodes) {
    if (n.kind == NodeKind::kLandmark && Lower(n.label) == l) out.push_back(n.id);
  }
  return out;
}

std::vector<std::pair<int, double>> Schema::Neighbours(int node_id) const {
  if (node_id < 0 || node_id >= static_cast<int>(adjacency_.size())) return {};
  return adjacency_[node_id];
}

std::vector<std::string> Schema::ClosestLabels(const std::string& label, int count) const {
  std::set<std::string> known;
  for (const SchemaNode& n : p_.nodes) {
    if (n.kind == NodeKind::kRoom || n.kind == NodeKind::kLandmark) known.insert(n.label);
  }
  std::vector<std::pair<int, std::string>> scored;
  for (const std::string& k : known) scored.push_back({EditDistance(label, k), k});
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (const auto& [d, k] : scored) {
    if (static_cast<int>(out.size()) >= count) break;
    out.push_back(k);
  }
  return out;
}

int EditDistance(const std::string& a0, const std::string& b0) {
  const std::string a = Lower(a0), b = Lower(b0);
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string SchemaToJson(const Schema& s) {
  json rooms = json::array(), landmarks = json::array(), nodes = json::array(), edges = json::array();
  for (const SchemaRoom& r : s.rooms()) {
    rooms.push_back({{"label", r.label}, {"label_px", Px(r.label_px)}, {"door_px", OptPx(r.door_px)},
                     {"entry_px", OptPx(r.entry_px)}});
  }
  for (const SchemaLandmark& l : s.landmarks()) {
    landmarks.push_back({{"kind", l.kind}, {"label", l.label}, {"px", Px(l.px)}});
  }
  for (const SchemaNode& n : s.nodes()) {
    nodes.push_back({{"id", n.id}, {"kind", NodeKindName(n.kind)}, {"label", n.label}, {"px", Px(n.px)}});
  }
  for (const SchemaEdge& e : s.edges()) edges.push_back(json::array({e.a, e.b, e.length_px}));
  const json j = {
      {"image", {{"width", s.image_width()}, {"height", s.image_height()}}},
      {"scale_m_per_px", s.scale_m_per_px() ? json(*s.scale_m_per_px()) : json(nullptr)},
      {"rooms", rooms},
      {"landmarks", landmarks},
      {"graph", {{"nodes", nodes}, {"edges", edges}}},
  };
  return j.dump(1) + "\n";
}

Schema SchemaFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    throw wf::InputError(source + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  const wf::StrictJson r(source);
  r.Keys(j, "schema", {"image", "scale_m_per_px", "rooms", "landmarks", "graph"});
  Schema::Parts p;
  r.Keys(j["image"], "image", {"width", "height"});
  p.image_width = r.Int(j["image"]["width"], "image.width");
  p.image_height = r.Int(j["image"]["height"], "image.height");
  if (!j["scale_m_per_px"].is_null()) {
    p.scale_m_per_px = r.Number(j["scale_m_per_px"], "scale_m_per_px");
    if (!(p.scale_m_per_px > 0)) r.Fail("scale_m_per_px", "must be > 0 or null");
  }
  const json& rooms = r.Array(j["rooms"], "rooms");
  for (size_t i = 0; i < rooms.size(); ++i) {
    const std::string f = "rooms[" + std::to_string(i) + "]";
    r.Keys(rooms[i], f, {"label", "label_px", "door_px", "entry_px"});
    p.rooms.push_back({r.String(rooms[i]["label"], f + ".label"),
                       r.Point(rooms[i]["label_px"], f + ".label_px"),
                       r.OptPoint(rooms[i]["door_px"], f + ".door_px"),
                       r.OptPoint(rooms[i]["entry_px"], f + ".entry_px")});
  }
  const json& lms = r.Array(j["landmarks"], "landmarks");
  for (size_t i = 0; i < lms.size(); ++i) {
    const std::string f = "landmarks[" + std::to_string(i) + "]";
    r.Keys(lms[i], f, {"kind", "label", "px"});
    p.landmarks.push_back({r.String(lms[i]["kind"], f + ".kind"), r.String(lms[i]["label"], f + ".label"),
                           r.Point(lms[i]["px"], f + ".px")});
  }
  r.Keys(j["graph"], "graph", {"nodes", "edges"});
  const json& nodes = r.Array(j["graph"]["nodes"], "graph.nodes");
  for (size_t i = 0; i < nodes.size(); ++i) {
    const std::string f = "graph.nodes[" + std::to_string(i) + "]";
    r.Keys(nodes[i], f, {"id", "kind", "label", "px"});
    SchemaNode n;
    n.id = r.Int(nodes[i]["id"], f + ".id");
    const std::string kind = r.String(nodes[i]["kind"], f + ".kind");
    if (kind == "room") n.kind = NodeKind::kRoom;
    else if (kind == "door") n.kind = NodeKind::kDoor;
    else if (kind == "hallway") n.kind = NodeKind::kHallway;
    else if (kind == "landmark") n.kind = NodeKind::kLandmark;
    else r.Fail(f + ".kind", "\"" + kind + "\": expected room, door, hallway or landmark");
    n.label = r.String(nodes[i]["label"], f + ".label");
    n.px = r.Point(nodes[i]["px"], f + ".px");
    p.nodes.push_back(n);
  }
  const json& edges = r.Array(j["graph"]["edges"], "graph.edges");
  for (size_t i = 0; i < edges.size(); ++i) {
    const std::string f = "graph.edges[" + std::to_string(i) + "]";
    const json& e = edges[i];
    if (!e.is_array() || e.size() != 3) r.Fail(f, "expected [id, id, length_px]");
    p.edges.push_back({r.Int(e[0], f + "[0]"), r.Int(e[1], f + "[1]"), r.Number(e[2], f + "[2]")});
  }
  return Schema::Build(std::move(p), source);
}

void WriteSchema(const std::filesystem::path& path, const Schema& schema) {
  wf::WriteFileAtomically(path, SchemaToJson(schema));
}

Schema ReadSchema(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw wf::InputError(path.string() + ": cannot open schema file");
  std::stringstream buf;
  buf << in.rdbuf();
  return SchemaFromJson(buf.str(), path.string());
}

}  // namespace navstack
