#include "navstack/guidance.h"

#include <chrono>
#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace navstack {

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kRouteStarted: return "route_started";
    case Outcome::kInstantGoalReached: return "instant_goal_reached";
    case Outcome::kLandmarkPassed: return "landmark_passed";
    case Outcome::kObstacleMet: return "obstacle_met";
    case Outcome::kArrived: return "arrived";
    case Outcome::kNoRoute: return "no_route";
    case Outcome::kCannotContinue: return "cannot_continue";
  }
  return "?";
}

// The single place where outcomes become words and belt patterns.
GuidanceEvent Announce(Outcome outcome, const std::string& detail) {
  GuidanceEvent e{outcome, detail, "", false};
  switch (outcome) {
    case Outcome::kRouteStarted: e.message = "Starting route. " + detail; break;
    case Outcome::kInstantGoalReached: e.message = detail; break;
    case Outcome::kLandmarkPassed: e.message = "Passing " + detail; break;
    case Outcome::kObstacleMet: e.message = "Obstacle ahead, keep " + detail; break;
    case Outcome::kArrived: e.message = "You have arrived at " + detail; e.stop_belt = true; break;
    case Outcome::kNoRoute: e.message = "No route. " + detail; e.stop_belt = true; break;
    case Outcome::kCannotContinue: e.message = "I cannot continue. " + detail; e.stop_belt = true; break;
  }
  return e;
}

void GuidanceOptions::Validate() const {
  auto fail = [](const std::string& f, double v, const char* want) {
    throw wf::InputError("guidance." + f + " = " + std::to_string(v) + ": must be " + want);
  };
  if (!(reach_m > 0 && reach_m <= 5)) fail("reach_m", reach_m, "in (0, 5]");
  if (!(arrive_m > 0 && arrive_m <= 5)) fail("arrive_m", arrive_m, "in (0, 5]");
  if (!(sharp_turn_deg > 0 && sharp_turn_deg <= 180)) fail("sharp_turn_deg", sharp_turn_deg, "in (0, 180]");
  if (!(halt_s >= 0 && halt_s <= 10)) fail("halt_s", halt_s, "in [0, 10]");
  if (!(body_radius_m >= 0)) fail("body_radius_m", body_radius_m, ">= 0");
  if (!(corridor_gate_m >= 0)) fail("corridor_gate_m", corridor_gate_m, ">= 0");
  if (!(obstacle_met_m > 0 && obstacle_met_m <= 10)) fail("obstacle_met_m", obstacle_met_m, "in (0, 10]");
  if (!(stuck_s > 0 && stuck_s <= 600)) fail("stuck_s", stuck_s, "in (0, 600]");
  model.Validate();
  prediction.Validate();
}

Guidance::Guidance(std::vector<GuidanceGoal> goals, std::vector<GuidanceLandmark> landmarks,
                   const GuidanceOptions& options)
    : goals_(std::move(goals)), landmarks_(std::move(landmarks)), options_(options), model_(options.model) {
  options_.Validate();
  if (goals_.empty()) throw wf::InputError("guidance: a route needs at least one instant goal");
}

namespace {
double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }
}  // namespace

GuidanceStep Guidance::Update(const PoseEstimate& pose, const std::vector<PerceivedObstacle>& obstacles,
                              std::chrono::nanoseconds now) {
  using std::chrono::duration;
  GuidanceStep step;
  const Eigen::Vector2d p = pose.position_m;
  double speed_mps = 0.0;
  if (last_pose_ && now > last_pose_->time) {
    speed_mps = (p - last_pose_->position_m).norm() / duration<double>(now - last_pose_->time).count();
  }
  last_pose_ = pose;
  last_pose_->time = now;
  if (finished()) {
    step.request.stop = true;
    step.goal_index = static_cast<int>(goal_);
    step.goal_m = goals_[goal_].position_m;
    return step;
  }
  // The first frame: begin at the end of the route leg nearest the walker (the route starts at the
  // start label's node, which may be behind the walker or inside a room); near-ties go to the later leg.
  if (!started_) {
    started_ = true;
    double best = 1e18;
    for (size_t i = 0; i + 1 < goals_.size(); ++i) {
      const Eigen::Vector2d a = goals_[i].position_m, ab = goals_[i + 1].position_m - a;
      const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double d = (a + t * ab - p).norm();
      if (d <= best + 0.3) { best = std::min(best, d); goal_ = i + 1; }
    }
    best_since_ = now;
  }
  // Advance through reached instant goals.
  auto turn_at = [&](size_t i) {
    const Eigen::Vector2d in = goals_[i].position_m - (i > 0 ? goals_[i - 1].position_m : p);
    const Eigen::Vector2d out = goals_[i + 1].position_m - goals_[i].position_m;
    return in.norm() > 1e-6 ? std::abs(WrapAngle(Heading(out) - Heading(in))) : 0.0;
  };
  // A sharp turn is "reached" earlier, by the distance the walker covers while reacting to the stop.
  auto reach = [&](size_t i) {
    return options_.reach_m + (turn_at(i) > options_.sharp_turn_deg * M_PI / 180.0 ? options_.halt_lead_m : 0.0);
  };
  while (goal_ + 1 < goals_.size() && (goals_[goal_].position_m - p).norm() < reach(goal_)) {
    const double turn = turn_at(goal_);
    ++goal_;
    step.events.push_back(Announce(Outcome::kInstantGoalReached, goals_[goal_].what));
    if (turn > options_.sharp_turn_deg * M_PI / 180.0) {
      halting_ = true;
      halt_since_ = now;
    }
    best_goal_distance_m_ = 1e18;
  }
  const GuidanceGoal& goal = goals_[goal_];
  const double d_goal = (goal.position_m - p).norm();
  step.goal_index = static_cast<int>(goal_);
  step.goal_m = goal.position_m;
  if (goal_ + 1 == goals_.size() && d_goal < options_.arrive_m) {
    arrived_ = true;
    const std::string& what = goal.what;
    step.events.push_back(Announce(Outcome::kArrived, what.rfind("arrive at ", 0) == 0 ? what.substr(10) : what));
    step.request.stop = true;
    return step;
  }
  // Landmarks passed: progress along the route is the goal's along distance minus what is left.
  const double along_m = goal.along_m - d_goal;
  while (next_landmark_ < landmarks_.size() && landmarks_[next_landmark_].along_m <= along_m) {
    const GuidanceLandmark& l = landmarks_[next_landmark_++];
    std::string what = (l.kind == "door" ? "room " : "") + l.label;
    if (l.position_m) {
      const Eigen::Vector2d dir = goal.position_m - p, to = *l.position_m - p;
      const double cross = dir.x() * to.y() - dir.y() * to.x();
      what += cross > 0 ? " on your left" : " on your right";
    }
    step.events.push_back(Announce(Outcome::kLandmarkPassed, what));
  }
  // Progress watchdog.
  if (d_goal < best_goal_distance_m_ - 0.3) {
    best_goal_distance_m_ = d_goal;
    best_since_ = now;
  } else if (!halting_ && duration<double>(now - best_since_).count() > options_.stuck_s) {
    failed_ = true;
    step.events.push_back(Announce(Outcome::kCannotContinue, "no progress towards " + goal.what));
    step.request.stop = true;
    return step;
  }
  // Pure pursuit: the walker is steered to a carrot `carrot_m` ahead of its projection on the current
  // leg (previous goal -> goal), so that sideways drift is corrected, not only the bearing to the goal.
  Eigen::Vector2d target = goal.position_m;
  if (goal_ > 0) {
    const Eigen::Vector2d a = goals_[goal_ - 1].position_m, ab = goal.position_m - a;
    const double len = ab.norm();
    if (len > 1e-6) {
      const double t = std::clamp((p - a).dot(ab) / len, 0.0, len);
      target = t + options_.carrot_m >= len ? goal.position_m : Eigen::Vector2d(a + (t + options_.carrot_m) / len * ab);
    }
  }
  const double d_target = (target - p).norm();
  // Obstacles in the way: near the segment from the walker to the goal.
  const Eigen::Vector2d dir = (goal.position_m - p) / std::max(d_goal, 1e-9);
  std::vector<Obstacle> in_way;
  double nearest_m = 1e18, nearest_lateral = 0;
  for (const PerceivedObstacle& o : obstacles) {
    const Eigen::Vector2d r = o.circle.position_m - p;
    const double along = r.dot(dir), lateral = dir.x() * r.y() - dir.y() * r.x();
    if (along <= 0 || along > d_goal) continue;
    // Walls are long components; the route keeps to the corridor, so only objects are steered round.
    if (o.component_extent_m > options_.max_object_extent_m) continue;
    if (std::abs(lateral) > o.circle.radius_m + options_.body_radius_m + options_.corridor_gate_m) continue;
    in_way.push_back(o.circle);
    if (o.distance_m < nearest_m) { nearest_m = o.distance_m; nearest_lateral = lateral; }
  }
  step.obstacles_in_way = static_cast<int>(in_way.size());
  const auto t0 = std::chrono::steady_clock::now();
  WalkerState start;
  start.position_m = p;
  start.heading_rad = pose.heading_rad;
  start.speed_mps = speed_mps;
  double cue_heading = Heading(target - p);
  (void)d_target;
  if (!in_way.empty()) {
    const PathPrediction pred = PredictPath(model_, start, goal.position_m, in_way, options_.prediction);
    cue_heading = pred.cue_heading_rad;
    step.predicted = true;
  }
  step.prediction_ms = std::chrono::steady_clock::now() - t0;
  if (!in_way.empty() && nearest_m < options_.obstacle_met_m &&
      (!last_obstacle_message_ || duration<double>(now - *last_obstacle_message_).count() > 5.0)) {
    last_obstacle_message_ = now;
    // Keep to the side away from the obstacle's centre.
    step.events.push_back(Announce(Outcome::kObstacleMet, nearest_lateral > 0 ? "right" : "left"));
  }
  step.cue_heading_rad = cue_heading;
  step.request.heading_error_rad = WrapAngle(cue_heading - pose.heading_rad);
  if (halting_) {
    const bool still = speed_mps < 0.05;
    if (duration<double>(now - halt_since_).count() >= options_.halt_s && still) {
      halting_ = false;
      turning_ = true;
    } else {
      step.request.stop = true;
    }
  }
  // After a halt, a large turn is cued on the outermost side so that the walker turns on the spot
  // instead of walking a wide arc (people turn in place for cues far to the side).
  if (turning_ && !step.request.stop) {
    const double e = step.request.heading_error_rad;
    if (std::abs(e) < options_.turn_done_deg * M_PI / 180.0) {
      turning_ = false;
    } else {
      step.request.heading_error_rad = std::copysign(std::max(std::abs(e), options_.turn_cue_deg * M_PI / 180.0), e);
    }
  }
  return step;
}

}  // namespace navstack
