#include "scenarios/tunables.h"

#include <cmath>
#include <sstream>

namespace scenarios {
std::string NumberText(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

namespace {

Tunable Real(std::string key, std::string unit, double min, double max, bool min_open, std::string doc,
             double Scenario::*field) {
  Tunable t;
  t.key = std::move(key);
  t.type = TunableType::kReal;
  t.unit = std::move(unit);
  t.min = min;
  t.max = max;
  t.min_open = min_open;
  t.doc = std::move(doc);
  t.field = field;
  return t;
}

Tunable Optional(std::string key, std::string unit, double min, double max, bool min_open, std::string doc,
                 std::optional<double> Scenario::*field) {
  Tunable t = Real(std::move(key), std::move(unit), min, max, min_open, std::move(doc), nullptr);
  t.field = field;
  return t;
}

Tunable Integer(std::string key, std::string unit, double min, double max, std::string doc, int Scenario::*field) {
  Tunable t = Real(std::move(key), std::move(unit), min, max, false, std::move(doc), nullptr);
  t.type = TunableType::kInteger;
  t.field = field;
  return t;
}

Tunable Seed(std::string key, std::string doc, unsigned Scenario::*field) {
  Tunable t = Real(std::move(key), "", 0, 4294967295.0, false, std::move(doc), nullptr);
  t.type = TunableType::kInteger;
  t.field = field;
  return t;
}

Tunable Flag(std::string key, std::string doc, bool Scenario::*field) {
  Tunable t;
  t.key = std::move(key);
  t.type = TunableType::kBool;
  t.doc = std::move(doc);
  t.field = field;
  return t;
}

Tunable Choice(std::string key, std::vector<std::string> choices, std::string doc, std::string Scenario::*field) {
  Tunable t;
  t.key = std::move(key);
  t.type = TunableType::kChoice;
  t.choices = std::move(choices);
  t.doc = std::move(doc);
  t.field = field;
  return t;
}

std::vector<Tunable> MakeTunables() {
  using S = Scenario;
  std::vector<Tunable> t;
  // World (generated plans).
  t.push_back(Seed("world.generate.seed", "seed of the floor-plan generator", &S::world_seed));
  t.push_back(Choice("world.generate.layout", {"double", "L", "T", "loop"}, "corridor layout", &S::layout));
  t.push_back(Integer("world.generate.rooms", "", 10, 60, "numbered rooms on the floor", &S::rooms));
  t.push_back(Choice("world.generate.style", {"solid", "double"}, "how walls are drawn", &S::style));
  t.push_back(Flag("world.generate.snapshot", "draw the plan as a phone photo of the posted sheet", &S::snapshot));
  t.push_back(Real("world.generate.scale_m_per_px", "m/px", 0.02, 0.1, false, "plan scale", &S::scale_m_per_px));
  t.push_back(Flag("world.generate.symmetric",
                   "layout double: the two sides mirror each other under a half turn (only the room numbers tell "
                   "the directions apart)", &S::symmetric));
  t.push_back(Real("world.generate.blank_corridor_m", "m", 0, 60, false,
                   "layout double: a corridor stretch this long with no door on either side (0: none)",
                   &S::blank_corridor_m));
  // Walker (belt_model::UserProfile).
  t.push_back(Real("walker.speed_mps", "m/s", 0, 3, true, "preferred walking speed", &S::speed_mps));
  t.push_back(Real("walker.perception_sigma_deg", "deg", 0, 60, false,
                   "error of a felt single-motor direction (funnelled cues: 1.5 times this)", &S::perception_sigma_deg));
  t.push_back(Real("walker.latency_s", "s", 0.05, 2, false, "reaction time to a new cue", &S::latency_s));
  t.push_back(Real("walker.latency_jitter_s", "s", 0, 0.5, false, "standard deviation of the reaction time",
                   &S::latency_jitter_s));
  t.push_back(Real("walker.miss_probability", "", 0, 1, false, "chance that a new cue goes unnoticed",
                   &S::miss_probability));
  t.push_back(Real("walker.turn_rate_deg_s", "deg/s", 10, 720, false,
                   "fastest turn on the spot (asked to turn around, before a sharp turn)", &S::turn_rate_deg_s));
  t.push_back(Flag("walker.cane", "the walker sweeps a long cane (feels obstacles within its reach)", &S::cane));
  // Belt (belt_model::CuePolicyOptions); the deadband stays well below the policy's 110-degree turn-around.
  t.push_back(Choice("belt.policy", {"nearest", "funnelled"},
                     "nearest motor, or two neighbouring motors funnelled to the angle between them", &S::belt_policy));
  t.push_back(Real("belt.deadband_deg", "deg", 0, 80, false, "heading error below which the belt is silent (on course)",
                   &S::deadband_deg));
  t.push_back(Real("belt.min_on_time_s", "s", 0, 10, false, "a cue stays at least this long (anti-buzz)",
                   &S::min_on_time_s));
  t.push_back(Real("belt.update_rate_hz", "Hz", 0, 100, true, "how often the cue may change", &S::update_rate_hz));
  t.push_back(Real("belt.hysteresis_deg", "deg", 0, 45, false, "a motor boundary must be crossed by this much",
                   &S::hysteresis_deg));
  t.push_back(Real("belt.smoothing_s", "s", 0, 5, false, "time constant of the heading error's smoothing",
                   &S::smoothing_s));
  t.push_back(Flag("belt.proportional_intensity", "intensity grows with the heading error", &S::proportional_intensity));
  // Sensors.
  t.push_back(Integer("sensors.width", "px", 16, 4096, "waist RGB-D camera width", &S::width));
  t.push_back(Integer("sensors.height", "px", 16, 4096, "waist RGB-D camera height", &S::height));
  t.push_back(Real("sensors.rate_hz", "Hz", 1, 100, false, "frame rate (the loop's rate)", &S::rate_hz));
  t.push_back(Choice("sensors.model", {"ideal", "kinect_v1"}, "the renderer's exact depth, or the Kinect v1 model",
                     &S::sensor_model));
  t.push_back(Flag("sensors.near_mode", "kinect_v1 only: readings from 0.5 m instead of 0.8 m", &S::near_mode));
  t.push_back(Flag("sensors.head_camera", "render the head camera when the stack asks (door signs)", &S::head_camera));
  // The run.
  t.push_back(Choice("localization", {"full", "vo+plan", "vo", "oracle"},
                     "where the stack's pose comes from: visual odometry from the true start corrected by matching "
                     "the depth against the plan and by the door signs the head camera reads (full, the default: "
                     "needs sensors.head_camera on), without the signs (vo+plan), the odometry alone (vo), or the "
                     "sim's truth (oracle: guidance-isolation tests only)",
                     &S::localization));
  t.push_back(Real("time_limit_s", "s", 0, 3600, true, "simulated time after which the run stops (incomplete)",
                   &S::time_limit_s));
  t.push_back(Seed("seed", "seed of the walker's and the sensor model's randomness", &S::seed));
  t.push_back(Choice("expect", {"arrive", "no_route"}, "the outcome the pass criteria expect", &S::expect));
  // Random obstacles.
  t.push_back(Integer("obstacles.random.count", "", 0, 50, "cylinders placed beside the route", &S::random_obstacles));
  t.push_back(Seed("obstacles.random.seed", "seed of their placement", &S::random_obstacle_seed));
  t.push_back(Real("obstacles.random.radius_m", "m", 0.05, 1, false, "their radius", &S::random_obstacle_radius_m));
  // Pass criteria.
  t.push_back(Real("pass.goal_radius_m", "m", 0, 10, true, "arrival counts within this distance of the goal",
                   &S::goal_radius_m));
  t.push_back(Integer("pass.max_obstacle_collisions", "", 0, 1000,
                      "most collisions with obstacles (one until the body is free of obstacles for 0.5 s)",
                      &S::max_obstacle_collisions));
  t.push_back(Real("pass.max_scrapes_per_100m", "/100m", 0, 1000, false,
                   "most wall and door-jamb scrapes per 100 m walked (one until the body is free of walls for 0.5 s)",
                   &S::max_scrapes_per_100m));
  t.push_back(Optional("pass.max_time_s", "s", 0, 3600, true, "most time to the goal (none: time_limit_s)",
                       &S::max_time_s));
  t.push_back(Optional("pass.min_clearance_m", "m", -1, 5, false,
                       "least clearance between the body and any solid (none: not checked)", &S::min_clearance_m));
  t.push_back(Optional("pass.max_recovery_s", "s", 0, 3600, false,
                       "every fault recovered from (pose within 0.5 m) within this long after it (none: not checked)",
                       &S::max_recovery_s));
  t.push_back(Optional("pass.max_recovery_m", "m", 0, 10000, false,
                       "every fault recovered from within this far walked after it (none: not checked)", &S::max_recovery_m));
  t.push_back(Optional("pass.max_confident_wrong_s", "s", 0, 3600, false,
                       "most seconds of confident wrong guidance (none: not checked)", &S::max_confident_wrong_s));
  return t;
}

}  // namespace

std::string ToString(TunableType type) {
  switch (type) {
    case TunableType::kReal: return "real";
    case TunableType::kInteger: return "integer";
    case TunableType::kBool: return "bool";
    case TunableType::kChoice: return "choice";
  }
  return "?";
}

std::string Tunable::RangeText() const {
  switch (type) {
    case TunableType::kBool: return "on | off";
    case TunableType::kChoice: {
      std::string s;
      for (const std::string& c : choices) {
        if (!s.empty()) s += " | ";
        s += c;
      }
      return s;
    }
    default: {
      // Appended piece by piece: "(" + std::string trips GCC 12's -Wrestrict false positive.
      std::string s = min_open ? "(" : "[";
      s += NumberText(min);
      s += ", ";
      s += NumberText(max);
      s += "]";
      return s;
    }
  }
}

std::string Tunable::ValueText(const Scenario& s) const {
  return std::visit(
      [&](auto member) -> std::string {
        const auto& v = s.*member;
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, bool>) {
          return v ? "on" : "off";
        } else if constexpr (std::is_same_v<V, std::string>) {
          return v;
        } else if constexpr (std::is_same_v<V, std::optional<double>>) {
          return v ? NumberText(*v) : "none";
        } else {
          return NumberText(static_cast<double>(v));
        }
      },
      field);
}

std::string Tunable::DefaultText() const {
  return ValueText(Scenario{});
}

std::string Tunable::Section() const {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? "" : key.substr(0, dot);
}

std::string Tunable::Leaf() const {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

const std::vector<Tunable>& Tunables() {
  static const std::vector<Tunable> all = MakeTunables();
  return all;
}

const Tunable* FindTunable(const std::string& key) {
  for (const Tunable& t : Tunables()) {
    if (t.key == key) return &t;
  }
  return nullptr;
}

}  // namespace scenarios
