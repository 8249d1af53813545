#include "tests/sim_avatar/guided_walk.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "belt_model/belt_geometry.h"
#include "navstack/fajen_warren.h"
#include "sim/mujoco_model.h"
#include "sim/sim_belt.h"

namespace sim_test {

using std::chrono::nanoseconds;

Eigen::Vector2d Carrot(const std::vector<Eigen::Vector2d>& route, const Eigen::Vector2d& p,
                       double ahead_m) {
  double best = 1e18, best_s = 0, s = 0;
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    const Eigen::Vector2d a = route[i], ab = route[i + 1] - route[i];
    const double len = ab.norm();
    if (len < 1e-9) continue;
    const double t = std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0);
    const double d = (a + t * ab - p).norm();
    if (d < best) {
      best = d;
      best_s = s + t * len;
    }
    s += len;
  }
  double target = std::min(best_s + ahead_m, s);
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    const double len = (route[i + 1] - route[i]).norm();
    if (len < 1e-9) continue;
    if (target <= len) return route[i] + target / len * (route[i + 1] - route[i]);
    target -= len;
  }
  return route.back();
}

namespace {

double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

}  // namespace

GuidedRun WalkRoute(const mjModel& model, const std::vector<Eigen::Vector2d>& route,
                    double heading_rad, const belt_model::UserProfile& profile, std::uint32_t seed,
                    const GuideOptions& guide, const sim::AvatarOptions& avatar_options) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  sim::MjDataPtr data = sim::MakeData(model);
  belt_model::BeltGeometry geometry;
  sim::Avatar avatar(model, *data, avatar_options, geometry, profile, seed,
                     {route.front(), heading_rad});
  sim::SimBelt belt(avatar);
  belt_model::CuePolicy policy(geometry, guide.policy);
  GuidedRun run;
  const nanoseconds period =
      std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / guide.cue_rate_hz));
  const nanoseconds end =
      std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(guide.max_s));
  nanoseconds next_cue{0}, next_trace{0};
  // `leg`: the route point the pursuit follows from; advanced when the walker reaches a corner.
  size_t leg = 0;
  bool halting = false;
  bool at_goal_once = false;
  while (avatar.time() < end) {
    if (avatar.time() >= next_cue) {
      const sim::AvatarPose pose = avatar.pose();
      const Eigen::Vector2d p = pose.position_m;
      const std::vector<Eigen::Vector2d> rest(route.begin() + leg, route.end());
      bool near_door = false;
      double ahead = guide.carrot_ahead_m;
      if (guide.door_point >= 0) {
        const Eigen::Vector2d door = route[guide.door_point];
        near_door = (door - p).norm() < guide.door_zone_m;
        if (near_door) ahead = guide.door_carrot_ahead_m;
      }
      const Eigen::Vector2d to = Carrot(rest, p, ahead) - p;
      belt_model::CueRequest request;
      request.heading_error_rad = navstack::WrapAngle(Heading(to) - pose.heading_rad);
      request.caution = guide.door_caution && near_door;
      // Stops (goal, sharp corners) are given early enough for the person to react.
      const double reaction_m = pose.speed_mps * guide.assumed_latency_s;
      const bool at_goal = (route.back() - p).norm() < guide.goal_radius_m + reaction_m;
      const double stop_at = guide.corner_stop_m + reaction_m;
      if (!halting && leg + 2 < route.size() && (route[leg + 1] - p).norm() < stop_at) {
        const Eigen::Vector2d in = route[leg + 1] - route[leg], out = route[leg + 2] - route[leg + 1];
        const double turn = std::abs(navstack::WrapAngle(Heading(out) - Heading(in)));
        ++leg;
        halting = turn > guide.sharp_turn_deg * kDeg;
      }
      if (halting && pose.speed_mps < 1e-6 && !avatar.perception().walking()) halting = false;
      request.stop = at_goal || at_goal_once || halting;
      policy.Drive(belt, request, avatar.time());
      belt.Poll(avatar.time());
      next_cue += period;
      if (at_goal) at_goal_once = true;
      if (at_goal_once && pose.speed_mps < 1e-6 && !avatar.perception().walking()) {
        run.stopped = true;
        break;
      }
    }
    if (avatar.time() >= next_trace) {
      run.trace_m.push_back(avatar.pose().position_m);
      next_trace += std::chrono::milliseconds(100);
    }
    avatar.Step();
  }
  run.collisions = avatar.touches();
  run.final_position_m = avatar.pose().position_m;
  run.commands = belt.commands_sent();
  run.duration_s = std::chrono::duration<double>(avatar.time()).count();
  return run;
}

}  // namespace sim_test
