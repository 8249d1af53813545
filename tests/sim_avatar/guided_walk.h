// Test guidance for the avatar: a stand-in for the navigation stack that computes cues from the
// avatar's TRUE pose along a known route and drives the sim belt through a CuePolicy.
//
// How it guides (what a sighted guide would do with a belt):
//  - pure pursuit: the cue points at the route point `carrot_ahead_m` past the closest route point;
//  - sharp corners (> sharp_turn_deg): a stop early enough for the person's reaction (distance
//    corner_stop_m + speed x assumed_latency_s), then the new leg is cued from where they stand;
//  - doors: the route carries the door as two points on the door's normal (in front of the gap and
//    the gap centre); within `door_zone_m` of the gap the carrot shortens to `door_carrot_ahead_m`
//    and the cue asks for caution (CueRequest::caution: the person slows down);
//  - the goal: a stop within goal_radius_m.
// Units: metres, seconds, radians; world frame of the MuJoCo world.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "belt_model/cue_perception.h"
#include "belt_model/cue_policy.h"
#include "sim/avatar.h"

namespace sim_test {

// Defaults: what the door walks in generated buildings were tuned to (avatar_building_test.cc).
struct GuideOptions {
  double cue_rate_hz = 30.0;
  double carrot_ahead_m = 1.5;
  double sharp_turn_deg = 60.0;
  double corner_stop_m = 0.0;      // stop this far before a sharp corner, plus the reaction distance
  double assumed_latency_s = 0.4;  // the guide's estimate of the person's reaction time (0: none)
  double goal_radius_m = 0.4;
  double max_s = 60.0;
  // Index of the route point at the door's gap centre (-1: no door handling).
  int door_point = -1;
  double door_zone_m = 2.5;          // within this of the gap centre:
  double door_carrot_ahead_m = 1.0;  //   the pursuit's look-ahead
  bool door_caution = true;          //   cues ask for caution (the person slows down)
  belt_model::CuePolicyOptions policy;  // nearest motor by default
};

struct GuidedRun {
  std::vector<sim::Touch> collisions;  // every touch
  Eigen::Vector2d final_position_m = Eigen::Vector2d::Zero();
  long commands = 0;
  bool stopped = false;  // stopped at the goal before max_s
  double duration_s = 0.0;
  std::vector<Eigen::Vector2d> trace_m;  // position every 0.1 s
};

// The point `ahead_m` along `route` past the route point closest to `p`.
Eigen::Vector2d Carrot(const std::vector<Eigen::Vector2d>& route, const Eigen::Vector2d& p,
                       double ahead_m);

// Walks the avatar (already injected in `model`) from route.front() facing `heading_rad` along
// `route` with a fresh mjData. Deterministic for a seed.
GuidedRun WalkRoute(const mjModel& model, const std::vector<Eigen::Vector2d>& route,
                    double heading_rad, const belt_model::UserProfile& profile, std::uint32_t seed,
                    const GuideOptions& guide = {}, const sim::AvatarOptions& avatar = {});

}  // namespace sim_test
