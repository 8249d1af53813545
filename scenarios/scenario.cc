#include "scenarios/scenario.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "common/atomic_file.h"
#include "common/error.h"
#include "scenarios/tunables.h"
#include "worlds/mesh_export.h"

namespace scenarios {
namespace {

// Flow collections nested deeper than this are refused before yaml-cpp parses them (its recursive
// parser would run out of stack); a scenario needs three levels.
constexpr int kMaxNesting = 32;

// Strict reading: every map is checked against its allowed keys (and for keys given twice, which
// yaml-cpp would otherwise resolve silently to the first), every scalar converted and range-checked
// with the key's path in the message.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw wf::InputError(file_ + ": " + key + ": " + what);
  }
  static std::string Line(const YAML::Node& n) { return "line " + std::to_string(n.Mark().line + 1); }

  // `n` must be a mapping whose keys are `allowed` plus the tunables of section `where`.
  void Keys(const YAML::Node& n, const std::string& where, std::set<std::string> allowed) const {
    if (!n.IsMap()) Fail(where.empty() ? "(top level)" : where, "must be a mapping");
    for (const Tunable& t : Tunables()) {
      if (t.Section() == where) allowed.insert(t.Leaf());
    }
    std::map<std::string, int> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) Fail(where.empty() ? "(top level)" : where, "a key must be a plain word (" + Line(kv.first) + ")");
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(Join(where, k), "unknown key (expected one of: " + list + ")");
      }
      const int line = kv.first.Mark().line + 1;
      if (const auto [it, fresh] = seen.emplace(k, line); !fresh) {
        Fail(Join(where, k), "given twice (lines " + std::to_string(it->second) + " and " + std::to_string(line) + ")");
      }
    }
  }
  static std::string Join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

  template <typename T>
  void Get(const YAML::Node& n, const std::string& where, const std::string& key, T& out) const {
    const YAML::Node v = n[key];
    if (!v) return;
    try {
      out = v.as<T>();
    } catch (const YAML::Exception&) {
      Fail(Join(where, key), "wrong type (" + Line(v) + ")");
    }
  }
  // A number that must be finite and within [lo, hi].
  void GetFinite(const YAML::Node& n, const std::string& where, const std::string& key, double lo, double hi,
                 double& out) const {
    const YAML::Node v = n[key];
    if (!v) return;
    out = AsNumber(v, Join(where, key));
    Range(out, lo, hi, Join(where, key));
  }
  double AsNumber(const YAML::Node& v, const std::string& key) const {
    double x = 0;
    try {
      if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "");
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, "expected a number (" + Line(v) + ")");
    }
    if (!std::isfinite(x)) Fail(key, v.Scalar() + ": must be a finite number (" + Line(v) + ")");
    return x;
  }
  void Range(double v, double lo, double hi, const std::string& key, bool lo_open = false) const {
    if (!(lo_open ? v > lo : v >= lo) || !(v <= hi)) {
      Fail(key + " = " + NumberText(v), std::string("must be in ") + (lo_open ? "(" : "[") + NumberText(lo) + ", " +
                                         NumberText(hi) + "]");
    }
  }

  // Reads every tunable of section `where` that `n` gives into `s`, checked against its declaration.
  void ReadTunables(const YAML::Node& n, const std::string& where, Scenario& s) const {
    for (const Tunable& t : scenarios::Tunables()) {
      if (t.Section() != where || !n[t.Leaf()]) continue;
      Read(t, n[t.Leaf()], s);
    }
  }

 private:
  void Read(const Tunable& t, const YAML::Node& v, Scenario& s) const {
    const std::string unit = t.unit.empty() ? "" : " " + t.unit;
    if (!v.IsScalar()) Fail(t.key, "expected a single value, " + t.RangeText() + unit + " (" + Line(v) + ")");
    auto number = [&](bool integer) {
      const double x = AsNumber(v, t.key);
      if (integer && x != std::floor(x)) Fail(t.key + " = " + v.Scalar(), "must be a whole number (" + Line(v) + ")");
      if (!(t.min_open ? x > t.min : x >= t.min) || !(x <= t.max)) {
        Fail(t.key + " = " + v.Scalar(), "must be in " + t.RangeText() + unit + " (" + Line(v) + ")");
      }
      return x;
    };
    std::visit(
        [&](auto member) {
          auto& out = s.*member;
          using V = std::decay_t<decltype(out)>;
          if constexpr (std::is_same_v<V, bool>) {
            try {
              out = v.as<bool>();
            } catch (const YAML::Exception&) {
              Fail(t.key + " = " + v.Scalar(), "must be on or off (true / false) (" + Line(v) + ")");
            }
          } else if constexpr (std::is_same_v<V, std::string>) {
            const std::string c = v.Scalar();
            if (std::find(t.choices.begin(), t.choices.end(), c) == t.choices.end()) {
              Fail(t.key + " = " + c, "must be one of " + t.RangeText() + " (" + Line(v) + ")");
            }
            out = c;
          } else if constexpr (std::is_same_v<V, double> || std::is_same_v<V, std::optional<double>>) {
            out = number(false);
          } else {
            out = static_cast<V>(number(true));
          }
        },
        t.field);
  }

  std::string file_;
};

// A quote opens a quoted scalar only where a scalar can start (an apostrophe inside plain text does not).
bool StartsScalar(const std::string& text, size_t i) {
  while (i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t')) --i;
  return i == 0 || std::string_view("\n[{,:-?").find(text[i - 1]) != std::string_view::npos;
}

// Refuses flow collections nested deeper than kMaxNesting, naming the line (brackets inside quoted
// strings and comments do not count).
void CheckNesting(const std::string& file, const std::string& text) {
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"') ++i;
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n')) comment = true;
    else if ((c == '"' || c == '\'') && StartsScalar(text, i)) quote = c;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) {
        throw wf::InputError(file + ": line " + std::to_string(line) + ": lists or mappings nested deeper than " +
                             std::to_string(kMaxNesting) + " levels (a scenario needs 3)");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

std::filesystem::path FindShared(const std::filesystem::path& from) {
  for (std::filesystem::path p = std::filesystem::absolute(from); !p.empty(); p = p.parent_path()) {
    if (std::filesystem::exists(p / "shared")) return p / "shared";
    if (p == p.parent_path()) break;
  }
  return std::filesystem::absolute(from) / ".." / ".." / "shared";
}

}  // namespace

std::filesystem::path SharedDir() { return FindShared(std::filesystem::current_path()); }

Scenario LoadScenario(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw wf::InputError(file.string() + ": no such scenario file");
  return ParseScenario(wf::ReadWholeFile(file), file);
}

namespace {

YAML::Node LoadYaml(const std::string& text, const std::string& f) {
  CheckNesting(f, text);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw wf::InputError(f + ": invalid YAML: line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

// One scenario from its mapping: a scenario file's root, or an episode of a suite (`label` names it in
// messages, "suite.yaml: episode e01"; its `id` is the name).
Scenario ParseNode(const YAML::Node& root, const std::filesystem::path& file, const std::string& label,
                   const std::string& name, bool episode) {
  Reader r(label);
  Scenario s;
  s.file = file;
  s.name = name;
  s.episode = episode;
  std::set<std::string> top = {"description", "world", "start", "goal", "obstacles", "walker", "belt", "sensors",
                               "save_frames", "faults", "pass"};
  if (episode) top.insert("id");
  r.Keys(root, "", top);
  const std::filesystem::path dir = file.parent_path();
  auto resolve = [&](std::string p) {
    const std::string tag = "${shared}";
    if (p.rfind(tag, 0) == 0) {
      s.needs_shared_data = true;
      return FindShared(dir) / p.substr(tag.size() + (p.size() > tag.size() && p[tag.size()] == '/'));
    }
    return std::filesystem::path(p).is_absolute() ? std::filesystem::path(p) : dir / p;
  };

  if (!root["world"]) r.Fail("world", "missing (generate: {...} or plan/annotations/scale_m_per_px)");
  const YAML::Node w = root["world"];
  r.Keys(w, "world", {"generate", "plan", "annotations", "scale_m_per_px"});
  if (w["generate"]) {
    if (w["plan"] || w["annotations"] || w["scale_m_per_px"]) {
      r.Fail("world", "give either generate or plan + annotations + scale_m_per_px, not both");
    }
    const YAML::Node g = w["generate"];
    r.Keys(g, "world.generate", {"seal_doors", "plan_walls_over_doors"});
    r.ReadTunables(g, "world.generate", s);
    if (s.symmetric && s.layout != "double") {
      r.Fail("world.generate.symmetric", "only with layout: double (a double-loaded corridor), not " + s.layout);
    }
    if (s.symmetric && s.rooms % 2 != 0) {
      r.Fail("world.generate.symmetric",
             "needs an even number of rooms, half on each side (rooms: " + std::to_string(s.rooms) + ")");
    }
    if (s.blank_corridor_m > 0 && s.layout != "double") {
      r.Fail("world.generate.blank_corridor_m", "only with layout: double (a double-loaded corridor), not " + s.layout);
    }
    if (s.blank_corridor_m > 0 && s.symmetric) {
      r.Fail("world.generate.blank_corridor_m", "not with symmetric: on (give one or the other)");
    }
    for (const char* key : {"seal_doors", "plan_walls_over_doors"}) {
      const YAML::Node v = g[key];
      if (v && !v.IsSequence()) {
        r.Fail(std::string("world.generate.") + key,
               "must be a list of room labels, e.g. [\"612\"] (" + Reader::Line(v) + ")");
      }
    }
    r.Get(g, "world.generate", "seal_doors", s.seal_doors);
    r.Get(g, "world.generate", "plan_walls_over_doors", s.plan_walls_over_doors);
    for (const std::string& label : s.plan_walls_over_doors) {
      if (std::find(s.seal_doors.begin(), s.seal_doors.end(), label) != s.seal_doors.end()) {
        r.Fail("world.generate.plan_walls_over_doors",
               "\"" + label + "\" is in seal_doors too (a sealed door is walled up on the plan already)");
      }
    }
  } else {
    s.generate = false;
    std::string plan, ann;
    r.Get(w, "world", "plan", plan);
    r.Get(w, "world", "annotations", ann);
    if (plan.empty()) r.Fail("world.plan", "missing (or give world.generate)");
    if (ann.empty()) r.Fail("world.annotations", "missing: a real plan needs its navigation-graph JSON");
    if (!w["scale_m_per_px"]) r.Fail("world.scale_m_per_px", "missing: metres per plan pixel");
    r.GetFinite(w, "world", "scale_m_per_px", 1e-4, 1, s.scale_m_per_px);
    s.plan_image = resolve(plan);
    s.annotations = resolve(ann);
    if (!s.needs_shared_data) {
      for (const auto& p : {s.plan_image, s.annotations}) {
        if (!std::filesystem::exists(p)) r.Fail("world", p.string() + ": no such file");
      }
    }
  }

  if (!root["start"]) r.Fail("start", "missing (label: EXIT, or x, y, heading_deg)");
  const YAML::Node st = root["start"];
  r.Keys(st, "start", {"label", "x", "y", "heading_deg"});
  r.Get(st, "start", "label", s.start_label);
  if (st["x"] || st["y"]) {
    if (!st["x"] || !st["y"]) r.Fail("start", "give both x and y");
    if (!s.start_label.empty()) r.Fail("start", "give either label or x, y");
    Eigen::Vector2d xy;
    r.GetFinite(st, "start", "x", -1e5, 1e5, xy.x());
    r.GetFinite(st, "start", "y", -1e5, 1e5, xy.y());
    s.start_xy_m = xy;
    r.GetFinite(st, "start", "heading_deg", -360, 360, s.start_heading_deg);
  } else if (s.start_label.empty()) {
    r.Fail("start", "give label or x, y");
  } else if (st["heading_deg"]) {
    r.Fail("start.heading_deg", "only with x, y (a labelled start faces along the route)");
  }
  r.Get(root, "", "goal", s.goal);
  if (s.goal.empty()) r.Fail("goal", "missing: the room label to go to");

  if (const YAML::Node o = root["obstacles"]) {
    r.Keys(o, "obstacles", {"items", "random"});
    if (const YAML::Node items = o["items"]) {
      if (!items.IsSequence()) r.Fail("obstacles.items", "must be a list");
      for (size_t i = 0; i < items.size(); ++i) {
        const std::string where = "obstacles.items[" + std::to_string(i) + "]";
        const YAML::Node it = items[i];
        r.Keys(it, where, {"shape", "x", "y", "route_fraction", "offset_m", "yaw_deg", "size_m", "radius_m",
                           "height_m", "mesh", "mesh_scale"});
        ScenarioObstacle ob;
        r.Get(it, where, "shape", ob.shape);
        if (ob.shape != "box" && ob.shape != "cylinder" && ob.shape != "mesh") {
          r.Fail(where + ".shape", ob.shape + ": must be box, cylinder or mesh");
        }
        std::string mesh;
        r.Get(it, where, "mesh", mesh);
        r.GetFinite(it, where, "mesh_scale", 1e-6, 1000, ob.mesh_scale);
        if (ob.shape == "mesh") {
          if (mesh.empty()) r.Fail(where + ".mesh", "missing: the mesh file of a shape: mesh obstacle");
          ob.mesh = resolve(mesh);
          if (!s.needs_shared_data) {
            if (!std::filesystem::is_regular_file(ob.mesh)) r.Fail(where + ".mesh", ob.mesh.string() + ": no such file");
            // Read now, so that a file assimp cannot read stops the run before any work.
            try {
              worlds::LoadMeshFile(ob.mesh, ob.mesh_scale);
            } catch (const std::exception& e) {
              r.Fail(where + ".mesh", ob.mesh.string() + ": not a mesh assimp can read (" + e.what() + ")");
            }
          }
        } else if (!mesh.empty() || it["mesh_scale"]) {
          r.Fail(where + (mesh.empty() ? ".mesh_scale" : ".mesh"), "only for shape: mesh");
        }
        if (it["x"] || it["y"]) {
          if (!it["x"] || !it["y"]) r.Fail(where, "give both x and y");
          if (it["route_fraction"] || it["offset_m"]) r.Fail(where, "give either x, y or route_fraction, offset_m");
          Eigen::Vector2d xy(0, 0);
          r.GetFinite(it, where, "x", -1e5, 1e5, xy.x());
          r.GetFinite(it, where, "y", -1e5, 1e5, xy.y());
          ob.xy_m = xy;
        }
        r.GetFinite(it, where, "route_fraction", 0, 1, ob.route_fraction);
        r.GetFinite(it, where, "offset_m", -5, 5, ob.offset_m);
        r.GetFinite(it, where, "yaw_deg", -360, 360, ob.yaw_deg);
        if (const YAML::Node v = it["size_m"]) {
          if (ob.shape != "box") r.Fail(where + ".size_m", "only for shape: box");
          if (!v.IsSequence() || v.size() != 3) r.Fail(where + ".size_m", "must be [x, y, z] in metres");
          for (int k = 0; k < 3; ++k) {
            const std::string key = where + ".size_m[" + std::to_string(k) + "]";
            ob.size_m[k] = r.AsNumber(v[k], key);
            r.Range(ob.size_m[k], 0.02, 5, key);
          }
        }
        if ((it["radius_m"] || it["height_m"]) && ob.shape != "cylinder") {
          r.Fail(where + (it["radius_m"] ? ".radius_m" : ".height_m"), "only for shape: cylinder");
        }
        r.GetFinite(it, where, "radius_m", 0.05, 2, ob.radius_m);
        r.GetFinite(it, where, "height_m", 0.1, 3, ob.height_m);
        s.obstacles.push_back(ob);
      }
    }
    if (const YAML::Node rnd = o["random"]) {
      r.Keys(rnd, "obstacles.random", {});
      r.ReadTunables(rnd, "obstacles.random", s);
    }
  }
  if (const YAML::Node wk = root["walker"]) {
    r.Keys(wk, "walker", {});
    r.ReadTunables(wk, "walker", s);
  }
  if (const YAML::Node b = root["belt"]) {
    r.Keys(b, "belt", {});
    r.ReadTunables(b, "belt", s);
  }
  if (const YAML::Node se = root["sensors"]) {
    r.Keys(se, "sensors", {});
    r.ReadTunables(se, "sensors", s);
    if (s.near_mode && s.sensor_model != "kinect_v1") r.Fail("sensors.near_mode", "only with model: kinect_v1");
  }
  r.ReadTunables(root, "", s);
  if (s.localization == "full" && !s.head_camera) {
    r.Fail("localization: full", "reads door signs with the head camera: needs sensors.head_camera on (or another "
           "localization: vo+plan, vo, oracle)");
  }
  if (const YAML::Node v = root["save_frames"]) {
    if (!v.IsScalar()) r.Fail("save_frames", "must be off, png, tum or fakenect (or true / false)");
    s.save_frames = v.Scalar();
    if (s.save_frames == "true") s.save_frames = "png";
    if (s.save_frames == "false") s.save_frames = "off";
    if (s.save_frames != "off" && s.save_frames != "png" && s.save_frames != "tum" && s.save_frames != "fakenect") {
      r.Fail("save_frames", s.save_frames + ": must be off, png, tum or fakenect (or true / false)");
    }
  }
  if (const YAML::Node f = root["faults"]) {
    if (!f.IsSequence()) r.Fail("faults", "must be a list");
    for (size_t i = 0; i < f.size(); ++i) {
      const std::string where = "faults[" + std::to_string(i) + "]";
      const YAML::Node it = f[i];
      r.Keys(it, where, {"kind", "at_s", "after_m", "duration_s", "to"});
      ScenarioFault fault;
      r.Get(it, where, "kind", fault.kind);
      if (fault.kind != "kidnap" && fault.kind != "blackout") r.Fail(where + ".kind", "must be kidnap or blackout");
      if (it["at_s"] && it["after_m"]) r.Fail(where, "give either at_s or after_m, not both");
      if (it["after_m"]) {
        // Where on the route, not when: the walk's timing (how long the start takes) does not move it.
        if (fault.kind != "kidnap") r.Fail(where + ".after_m", "only for kind: kidnap (a blackout is timed: at_s)");
        double m = 0;
        r.GetFinite(it, where, "after_m", 0, 10000, m);
        fault.after_m = m;
      } else {
        if (!it["at_s"]) r.Fail(where + ".at_s", "missing: when it happens (sim seconds), or after_m for a kidnap");
        r.GetFinite(it, where, "at_s", 0, 3600, fault.at_s);
      }
      if (fault.kind == "blackout") {
        if (!it["duration_s"]) r.Fail(where + ".duration_s", "missing: how long the cameras see nothing");
        if (it["to"]) r.Fail(where + ".to", "only for kind: kidnap");
        r.GetFinite(it, where, "duration_s", 0.01, 600, fault.duration_s);
      } else {
        if (it["duration_s"]) r.Fail(where + ".duration_s", "only for kind: blackout");
        const YAML::Node to = it["to"];
        if (!to) r.Fail(where + ".to", "missing: {x, y}, where the walker is put");
        r.Keys(to, where + ".to", {"x", "y"});
        if (!to["x"] || !to["y"]) r.Fail(where + ".to", "give both x and y");
        r.GetFinite(to, where + ".to", "x", -1e5, 1e5, fault.to_m.x());
        r.GetFinite(to, where + ".to", "y", -1e5, 1e5, fault.to_m.y());
      }
      if (!fault.after_m && !s.faults.empty() && !s.faults.back().after_m && fault.at_s < s.faults.back().at_s) {
        r.Fail(where + ".at_s", "faults must be listed by time");
      }
      s.faults.push_back(fault);
    }
  }
  if (const YAML::Node p = root["pass"]) {
    if (p.IsMap() && p["max_collisions"]) {
      r.Fail("pass.max_collisions", "replaced: give max_obstacle_collisions (obstacle hits, default 0) and "
                                    "max_scrapes_per_100m (wall and door-jamb scrapes per 100 m walked, default 2) "
                                    "instead (" + r.Line(p["max_collisions"]) + ")");
    }
    r.Keys(p, "pass", {});
    r.ReadTunables(p, "pass", s);
  }
  std::string description;
  r.Get(root, "", "description", description);
  return s;
}

bool ValidId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  }
  return id.front() != '.';
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::filesystem::path& file) {
  const std::string f = file.string();
  return ParseNode(LoadYaml(text, f), file, f, file.stem().string(), false);
}

std::vector<Scenario> ParseScenarios(const std::string& text, const std::filesystem::path& file) {
  const std::string f = file.string();
  const YAML::Node root = LoadYaml(text, f);
  if (!root.IsMap() || !root["episodes"]) return {ParseNode(root, file, f, file.stem().string(), false)};
  const Reader r(f);
  r.Keys(root, "", {"description", "episodes"});
  const YAML::Node list = root["episodes"];
  if (!list.IsSequence() || list.size() == 0) {
    r.Fail("episodes", "must be a non-empty list of scenarios, each with an id (" + Reader::Line(list) + ")");
  }
  std::vector<Scenario> out;
  std::map<std::string, int> seen;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node e = list[i];
    const std::string where = "episodes[" + std::to_string(i) + "]";
    if (!e.IsMap()) r.Fail(where, "must be a mapping (" + Reader::Line(e) + ")");
    const YAML::Node id = e["id"];
    if (!id || !id.IsScalar()) r.Fail(where + ".id", "missing: every episode has an id (" + Reader::Line(e) + ")");
    const std::string name = id.Scalar();
    if (!ValidId(name)) {
      r.Fail(where + ".id = " + name, "must be 1-64 letters, digits, '_', '-' or '.' (" + Reader::Line(id) + ")");
    }
    const int line = id.Mark().line + 1;
    if (const auto [it, fresh] = seen.emplace(name, line); !fresh) {
      r.Fail(where + ".id = " + name, "given twice (lines " + std::to_string(it->second) + " and " +
                                          std::to_string(line) + ")");
    }
    out.push_back(ParseNode(e, file, f + ": episode " + name, name, true));
  }
  return out;
}

std::vector<Scenario> LoadScenarios(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw wf::InputError(file.string() + ": no such scenario file");
  return ParseScenarios(wf::ReadWholeFile(file), file);
}

}  // namespace scenarios
