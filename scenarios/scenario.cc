#include "scenarios/scenario.h"

#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "common/error.h"

namespace scenarios {
namespace {

// Strict reading: every map is checked against its allowed keys, every scalar converted with the
// key's path in the message.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw wf::InputError(file_ + ": " + key + ": " + what);
  }
  void Keys(const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed) const {
    if (!n.IsMap()) Fail(where.empty() ? "(top level)" : where, "must be a mapping");
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(Join(where, k), "unknown key (expected one of: " + list + ")");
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
      Fail(Join(where, key), "wrong type (line " + std::to_string(v.Mark().line + 1) + ")");
    }
  }
  void Range(double v, double lo, double hi, const std::string& key, bool lo_open = false) const {
    if (!(lo_open ? v > lo : v >= lo) || !(v <= hi)) {
      std::ostringstream s;
      s << v << ": must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
      Fail(key, s.str());
    }
  }

 private:
  std::string file_;
};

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
  const std::string f = file.string();
  if (!std::filesystem::is_regular_file(file)) throw wf::InputError(f + ": no such scenario file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(f);
  } catch (const YAML::Exception& e) {
    throw wf::InputError(f + ": invalid YAML: line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Reader r(f);
  Scenario s;
  s.file = file;
  s.name = file.stem().string();
  r.Keys(root, "", {"description", "world", "start", "goal", "obstacles", "walker", "belt", "sensors",
                    "localization", "time_limit_s", "seed", "save_frames", "expect", "pass"});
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
    if (w["plan"] || w["annotations"]) r.Fail("world", "give either generate or plan + annotations, not both");
    const YAML::Node g = w["generate"];
    r.Keys(g, "world.generate", {"seed", "layout", "rooms", "style", "snapshot", "scale_m_per_px", "seal_doors"});
    r.Get(g, "world.generate", "seed", s.world_seed);
    r.Get(g, "world.generate", "layout", s.layout);
    r.Get(g, "world.generate", "rooms", s.rooms);
    r.Get(g, "world.generate", "style", s.style);
    r.Get(g, "world.generate", "snapshot", s.snapshot);
    r.Get(g, "world.generate", "scale_m_per_px", s.scale_m_per_px);
    r.Get(g, "world.generate", "seal_doors", s.seal_doors);
  } else {
    s.generate = false;
    std::string plan, ann;
    r.Get(w, "world", "plan", plan);
    r.Get(w, "world", "annotations", ann);
    s.scale_m_per_px = 0;
    r.Get(w, "world", "scale_m_per_px", s.scale_m_per_px);
    if (plan.empty()) r.Fail("world.plan", "missing (or give world.generate)");
    if (ann.empty()) r.Fail("world.annotations", "missing: a real plan needs its navigation-graph JSON");
    r.Range(s.scale_m_per_px, 0, 1, "world.scale_m_per_px", true);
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
    r.Get(st, "start", "x", xy.x());
    r.Get(st, "start", "y", xy.y());
    s.start_xy_m = xy;
    r.Get(st, "start", "heading_deg", s.start_heading_deg);
  } else if (s.start_label.empty()) {
    r.Fail("start", "give label or x, y");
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
        if (ob.shape == "mesh") {
          if (mesh.empty()) r.Fail(where + ".mesh", "missing: the mesh file of a shape: mesh obstacle");
          ob.mesh = resolve(mesh);
          if (!s.needs_shared_data && !std::filesystem::is_regular_file(ob.mesh)) {
            r.Fail(where + ".mesh", ob.mesh.string() + ": no such file");
          }
        } else if (!mesh.empty()) {
          r.Fail(where + ".mesh", "only for shape: mesh");
        }
        r.Get(it, where, "mesh_scale", ob.mesh_scale);
        r.Range(ob.mesh_scale, 0, 1000, where + ".mesh_scale", true);
        if (it["x"] || it["y"]) {
          Eigen::Vector2d xy(0, 0);
          r.Get(it, where, "x", xy.x());
          r.Get(it, where, "y", xy.y());
          ob.xy_m = xy;
        }
        r.Get(it, where, "route_fraction", ob.route_fraction);
        r.Range(ob.route_fraction, 0, 1, where + ".route_fraction");
        r.Get(it, where, "offset_m", ob.offset_m);
        r.Get(it, where, "yaw_deg", ob.yaw_deg);
        if (it["size_m"]) {
          std::vector<double> v;
          r.Get(it, where, "size_m", v);
          if (v.size() != 3) r.Fail(where + ".size_m", "must be [x, y, z] in metres");
          ob.size_m = {v[0], v[1], v[2]};
        }
        r.Get(it, where, "radius_m", ob.radius_m);
        r.Range(ob.radius_m, 0.05, 2, where + ".radius_m");
        r.Get(it, where, "height_m", ob.height_m);
        r.Range(ob.height_m, 0.1, 3, where + ".height_m");
        s.obstacles.push_back(ob);
      }
    }
    if (const YAML::Node rnd = o["random"]) {
      r.Keys(rnd, "obstacles.random", {"count", "seed", "radius_m"});
      r.Get(rnd, "obstacles.random", "count", s.random_obstacles);
      r.Range(s.random_obstacles, 0, 50, "obstacles.random.count");
      r.Get(rnd, "obstacles.random", "seed", s.random_obstacle_seed);
      r.Get(rnd, "obstacles.random", "radius_m", s.random_obstacle_radius_m);
      r.Range(s.random_obstacle_radius_m, 0.05, 1, "obstacles.random.radius_m");
    }
  }
  if (const YAML::Node wk = root["walker"]) {
    r.Keys(wk, "walker", {"speed_mps", "perception_sigma_deg", "latency_s", "latency_jitter_s", "miss_probability", "cane"});
    r.Get(wk, "walker", "speed_mps", s.speed_mps);
    r.Get(wk, "walker", "perception_sigma_deg", s.perception_sigma_deg);
    r.Get(wk, "walker", "latency_s", s.latency_s);
    r.Get(wk, "walker", "latency_jitter_s", s.latency_jitter_s);
    r.Get(wk, "walker", "miss_probability", s.miss_probability);
    r.Get(wk, "walker", "cane", s.cane);
  }
  if (const YAML::Node b = root["belt"]) {
    r.Keys(b, "belt", {"policy", "deadband_deg", "min_on_time_s", "update_rate_hz", "hysteresis_deg", "smoothing_s",
                       "proportional_intensity"});
    r.Get(b, "belt", "policy", s.belt_policy);
    if (s.belt_policy != "nearest" && s.belt_policy != "funnelled") r.Fail("belt.policy", s.belt_policy + ": must be nearest or funnelled");
    r.Get(b, "belt", "deadband_deg", s.deadband_deg);
    r.Get(b, "belt", "min_on_time_s", s.min_on_time_s);
    r.Get(b, "belt", "update_rate_hz", s.update_rate_hz);
    r.Get(b, "belt", "hysteresis_deg", s.hysteresis_deg);
    r.Get(b, "belt", "smoothing_s", s.smoothing_s);
    r.Get(b, "belt", "proportional_intensity", s.proportional_intensity);
  }
  if (const YAML::Node se = root["sensors"]) {
    r.Keys(se, "sensors", {"width", "height", "rate_hz", "model", "near_mode", "head_camera"});
    r.Get(se, "sensors", "width", s.width);
    r.Get(se, "sensors", "height", s.height);
    r.Get(se, "sensors", "rate_hz", s.rate_hz);
    r.Range(s.width, 16, 4096, "sensors.width");
    r.Range(s.height, 16, 4096, "sensors.height");
    r.Range(s.rate_hz, 1, 100, "sensors.rate_hz");
    r.Get(se, "sensors", "model", s.sensor_model);
    if (s.sensor_model != "ideal" && s.sensor_model != "kinect_v1") {
      r.Fail("sensors.model", s.sensor_model + ": must be ideal or kinect_v1");
    }
    r.Get(se, "sensors", "near_mode", s.near_mode);
    if (s.near_mode && s.sensor_model != "kinect_v1") r.Fail("sensors.near_mode", "only with model: kinect_v1");
    r.Get(se, "sensors", "head_camera", s.head_camera);  // on | off (YAML booleans)
  }
  r.Get(root, "", "localization", s.localization);
  if (s.localization != "oracle") r.Fail("localization", s.localization + ": only oracle is available");
  r.Get(root, "", "time_limit_s", s.time_limit_s);
  r.Range(s.time_limit_s, 0, 3600, "time_limit_s", true);
  r.Get(root, "", "seed", s.seed);
  r.Get(root, "", "save_frames", s.save_frames);
  if (s.save_frames == "true") s.save_frames = "png";
  if (s.save_frames == "false") s.save_frames = "off";
  if (s.save_frames != "off" && s.save_frames != "png" && s.save_frames != "tum" && s.save_frames != "fakenect") {
    r.Fail("save_frames", s.save_frames + ": must be off, png, tum or fakenect (or true / false)");
  }
  r.Get(root, "", "expect", s.expect);
  if (s.expect != "arrive" && s.expect != "no_route") r.Fail("expect", s.expect + ": must be arrive or no_route");
  s.max_time_s = s.time_limit_s;
  if (const YAML::Node p = root["pass"]) {
    r.Keys(p, "pass", {"goal_radius_m", "max_collisions", "max_time_s", "min_clearance_m"});
    r.Get(p, "pass", "goal_radius_m", s.goal_radius_m);
    r.Range(s.goal_radius_m, 0, 10, "pass.goal_radius_m", true);
    r.Get(p, "pass", "max_collisions", s.max_collisions);
    r.Range(s.max_collisions, 0, 1000, "pass.max_collisions");
    r.Get(p, "pass", "max_time_s", s.max_time_s);
    r.Get(p, "pass", "min_clearance_m", s.min_clearance_m);
  }
  std::string description;
  r.Get(root, "", "description", description);
  return s;
}

}  // namespace scenarios
