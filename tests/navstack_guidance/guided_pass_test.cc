// Guidance in a closed loop without the simulator: a straight corridor, one object off its centre
// line, and a person who feels the belt as the scenario walker does (belt_model::CuePerception:
// latency, motor localisation error, missed cues) and walks by the Fajen-Warren model. What the
// stack perceives is drawn from the true geometry the way obstacle perception reports it: wall
// pieces as circles round 0.5 m stretches of the wall face, the object as the circle round its
// visible face, only within the camera's range and field of view.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "belt_model/belt_geometry.h"
#include "belt_model/cue_perception.h"
#include "belt_model/cue_policy.h"
#include "navstack/fajen_warren.h"
#include "navstack/guidance.h"

namespace navstack {
namespace {

using std::chrono::nanoseconds;

constexpr double kBodyM = 0.25;
constexpr double kWallY = 0.9;  // walls at y = +-0.9: a 1.8 m corridor, as in the generated floors
const Eigen::Vector2d kObject(6.0, -0.3);
constexpr double kObjectR = 0.3;  // leaves 0.3 m on the right (the body does not fit) and 0.9 m on the left
constexpr double kRangeM = 5.0, kHalfFovRad = 27.75 * M_PI / 180.0;

bool InView(const Eigen::Vector2d& p, double heading_rad, const Eigen::Vector2d& q) {
  const Eigen::Vector2d r = q - p;
  const double bearing = std::remainder(std::atan2(r.y(), r.x()) - heading_rad, 2.0 * M_PI);
  return r.norm() < kRangeM && std::abs(bearing) < kHalfFovRad;
}

std::vector<PerceivedObstacle> Perceive(const Eigen::Vector2d& p, double heading_rad) {
  std::vector<PerceivedObstacle> out;
  for (double x = -2.0; x < 16.0; x += 0.5) {
    for (double y : {kWallY, -kWallY}) {
      const Eigen::Vector2d c(x + 0.25, y);
      if (!InView(p, heading_rad, c)) continue;
      PerceivedObstacle o;
      o.circle = {c, 0.3};
      o.component_extent_m = 4.0;
      out.push_back(o);
    }
  }
  // The visible face of the object: its centroid lies nearer the camera than the centre.
  const Eigen::Vector2d to = (kObject - p).normalized();
  const Eigen::Vector2d face = kObject - 0.15 * to;
  if (InView(p, heading_rad, face)) {
    PerceivedObstacle o;
    o.circle = {face, 0.28};
    o.component_extent_m = 0.6;
    out.push_back(o);
  }
  return out;
}

struct Walk {
  double object_clearance_m = 1e9;  // body edge to the object's edge
  double wall_clearance_m = 1e9;    // body edge to the nearer wall
  bool passed = false;              // got beyond the object
  double y_at_object_m = 0.0;       // where the body was when level with the object
};

Walk WalkPast(unsigned seed) {
  const belt_model::BeltGeometry geometry;
  belt_model::CuePolicy policy(geometry, {});
  belt_model::CuePerception person(geometry, {}, seed);
  const FajenWarrenModel legs;
  Guidance guidance({{{-1.0, 0.0}, "start", 0.0}, {{14.0, 0.0}, "arrive at 605", 15.0}}, {});
  // Nobody sets off exactly along the corridor: the start heading is off by N(0, 5 deg).
  std::mt19937 rng(seed + 1000);
  WalkerState s;
  s.heading_rad = std::normal_distribution<double>(0.0, 5.0 * M_PI / 180.0)(rng);
  Walk w;
  const nanoseconds frame = std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / 30.0));
  const nanoseconds step(10'000'000);  // 100 Hz, the model's step
  nanoseconds next_frame{0};
  for (nanoseconds now{0}; now < std::chrono::seconds(14) && s.position_m.x() < 10.0; now += step) {
    if (now >= next_frame) {
      next_frame += frame;
      PoseEstimate pose;
      pose.position_m = s.position_m;
      pose.heading_rad = s.heading_rad;
      pose.valid = true;
      const GuidanceStep g = guidance.Update(pose, Perceive(s.position_m, s.heading_rad), now);
      if (auto c = policy.Update(g.request, now)) person.Feel(*c, now, s.heading_rad);
    }
    person.Update(now, s.position_m, s.heading_rad);
    const bool stop = !person.walking() || person.turn_in_place(s.heading_rad);
    legs.Step(s, person.BelievedGoal(s.position_m), {}, stop, person.speed_scale());
    // A wall stops the body (as the simulator's contact does); it does not pass through.
    s.position_m.y() = std::clamp(s.position_m.y(), -kWallY + kBodyM, kWallY - kBodyM);
    w.object_clearance_m = std::min(w.object_clearance_m, (s.position_m - kObject).norm() - kObjectR - kBodyM);
    w.wall_clearance_m = std::min(w.wall_clearance_m, kWallY - std::abs(s.position_m.y()) - kBodyM);
    if (std::abs(s.position_m.x() - kObject.x()) < 0.01) w.y_at_object_m = s.position_m.y();
  }
  w.passed = s.position_m.x() > kObject.x() + 1.0;
  return w;
}

TEST(GuidedPass, WalkersPassTheObjectOnTheWideSide) {
  // Twenty people (seeds), each with their own cue localisation errors (10 deg) and reaction times
  // (0.4 s). The gap beside the object is 0.9 m for a 0.5 m body: with turns felt to +-10 deg this
  // is hard, and the numbers below are what guidance achieves today (a regression floor, not a goal).
  int wide_side = 0, untouched = 0, wall_free = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Walk w = WalkPast(seed);
    EXPECT_TRUE(w.passed) << "seed " << seed;
    wide_side += w.y_at_object_m > 0.05;
    untouched += w.object_clearance_m > 0.0;
    wall_free += w.wall_clearance_m > 0.0;
  }
  EXPECT_GE(wide_side, 16);
  EXPECT_GE(untouched, 9);
  EXPECT_GE(wall_free, 15);
}

}  // namespace
}  // namespace navstack
