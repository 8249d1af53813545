#include "navstack/guidance.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <functional>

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
    case Outcome::kPositionUncertain: return "position_uncertain";
    case Outcome::kPositionFound: return "position_found";
    case Outcome::kLookAround: return "look_around";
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
    case Outcome::kPositionUncertain:
      e.message = detail == "start" ? "Please wait. I am finding where you are." : "Please stop. I am not sure where you are.";
      e.stop_belt = true;
      break;
    case Outcome::kPositionFound: e.message = "Position found, carry on."; break;
    case Outcome::kLookAround: e.message = "Please turn around slowly, so that I can see where you are."; break;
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
  if (!(stuck_recover_s > 0 && stuck_recover_s <= stuck_s)) fail("stuck_recover_s", stuck_recover_s, "in (0, stuck_s]");
  if (!(stuck_move_m > 0 && stuck_move_m <= 5)) fail("stuck_move_m", stuck_move_m, "in (0, 5]");
  if (!(recover_s > 0 && recover_s <= 30)) fail("recover_s", recover_s, "in (0, 30]");
  if (!(wall_margin_m >= 0 && wall_margin_m <= 1)) fail("wall_margin_m", wall_margin_m, "in [0, 1]");
  if (!(wall_look_m > 0 && wall_look_m <= 10)) fail("wall_look_m", wall_look_m, "in (0, 10]");
  if (!(memory_s >= 0 && memory_s <= 30)) fail("memory_s", memory_s, "in [0, 30]");
  if (!(cue_smoothing_s >= 0 && cue_smoothing_s <= 5)) fail("cue_smoothing_s", cue_smoothing_s, "in [0, 5]");
  if (!(max_lane_m >= 0 && max_lane_m <= 5)) fail("max_lane_m", max_lane_m, "in [0, 5]");
  if (!(lane_look_m > 0 && lane_look_m <= 10)) fail("lane_look_m", lane_look_m, "in (0, 10]");
  if (!(pass_margin_m >= 0 && pass_margin_m <= 2)) fail("pass_margin_m", pass_margin_m, "in [0, 2]");
  if (!(reaction_s >= 0 && reaction_s <= 3)) fail("reaction_s", reaction_s, "in [0, 3]");
  if (!(max_approach_deg > 0 && max_approach_deg <= 90)) fail("max_approach_deg", max_approach_deg, "in (0, 90]");
  if (!(arrive_slack_m >= 0 && arrive_slack_m <= 2)) fail("arrive_slack_m", arrive_slack_m, "in [0, 2]");
  if (!(caution_m >= 0 && caution_m <= 10)) fail("caution_m", caution_m, "in [0, 10]");
  if (!(door_check_m >= 0 && door_check_m <= 10)) fail("door_check_m", door_check_m, "in [0, 10]");
  if (!(min_confidence >= 0 && min_confidence <= 1)) fail("min_confidence", min_confidence, "in [0, 1]");
  if (!(resume_confidence >= min_confidence && resume_confidence <= 1)) {
    fail("resume_confidence", resume_confidence, "in [min_confidence, 1]");
  }
  if (!(uncertain_after_s >= 0 && uncertain_after_s <= 10)) fail("uncertain_after_s", uncertain_after_s, "in [0, 10]");
  if (!(max_heading_sd_deg > 0 && max_heading_sd_deg <= 90)) fail("max_heading_sd_deg", max_heading_sd_deg, "in (0, 90]");
  if (!(max_cross_sd_m > 0 && max_cross_sd_m <= 5)) fail("max_cross_sd_m", max_cross_sd_m, "in (0, 5]");
  if (!(along_sd_factor >= 0 && along_sd_factor <= 20)) fail("along_sd_factor", along_sd_factor, "in [0, 20]");
  if (!(look_around_after_s >= 0 && look_around_after_s <= 60)) fail("look_around_after_s", look_around_after_s, "in [0, 60]");
  if (!(look_arounds >= 0 && look_arounds <= 4)) fail("look_arounds", look_arounds, "in [0, 4]");
  if (!(look_around_max_s >= 1 && look_around_max_s <= 60)) fail("look_around_max_s", look_around_max_s, "in [1, 60]");
  if (!(resume_cue_deg > 0 && resume_cue_deg <= 90)) fail("resume_cue_deg", resume_cue_deg, "in (0, 90]");
  if (!(resume_moved_m > 0 && resume_moved_m <= 3)) fail("resume_moved_m", resume_moved_m, "in (0, 3]");
  if (!(uncertain_give_up_s >= uncertain_after_s && uncertain_give_up_s <= 600)) {
    fail("uncertain_give_up_s", uncertain_give_up_s, "in [uncertain_after_s, 600]");
  }
  if (!(jump_m > 0 && jump_m <= 100)) fail("jump_m", jump_m, "in (0, 100]");
  if (!(max_walk_speed_mps > 0 && max_walk_speed_mps <= 20)) fail("max_walk_speed_mps", max_walk_speed_mps, "in (0, 20]");
  model.Validate();
  prediction.Validate();
}

Guidance::Guidance(std::vector<GuidanceGoal> goals, std::vector<GuidanceLandmark> landmarks,
                   const GuidanceOptions& options, std::optional<Eigen::Vector2d> route_start_m)
    : goals_(std::move(goals)),
      route_start_m_(route_start_m),
      landmarks_(std::move(landmarks)),
      options_(options),
      model_(options.model) {
  options_.Validate();
  if (goals_.empty()) throw wf::InputError("guidance: a route needs at least one instant goal");
}

namespace {

double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }
Eigen::Vector2d Unit(double heading_rad) { return {std::cos(heading_rad), std::sin(heading_rad)}; }
Eigen::Vector2d LeftOf(const Eigen::Vector2d& u) { return {-u.y(), u.x()}; }

// How far a remembered wall piece reaches off the wall's face. A piece is a circle round a 0.5 m
// square of grid cells (obstacle_perception.h) whose centre lies on the face: its radius is the
// piece's length along the wall, not its depth into the corridor, and would make every corridor
// look 0.5 m narrower than it is. One grid cell is what it really reaches.
constexpr double kWallDepthM = 0.1;
double LateralRadius(const Obstacle& circle, bool wall) {
  return wall ? std::min(circle.radius_m, kWallDepthM) : circle.radius_m;
}

// The point of segment a-b nearest p.
Eigen::Vector2d Nearest(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 1e-12 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return a + t * ab;
}

}  // namespace


void Guidance::Remember(const std::vector<PerceivedObstacle>& obstacles, std::chrono::nanoseconds now) {
  // One entry per 0.2 m cell of the world plane (the latest sighting wins), so that a wall seen on
  // many frames is one set of circles and memory stays bounded by the area seen.
  const auto expired = [&](const Seen& s) {
    return std::chrono::duration<double>(now - s.time).count() > options_.memory_s;
  };
  memory_.erase(std::remove_if(memory_.begin(), memory_.end(), expired), memory_.end());
  for (const PerceivedObstacle& o : obstacles) {
    const bool wall = o.component_extent_m > options_.max_object_extent_m;
    Seen seen{o.circle, wall, now};
    bool merged = false;
    for (Seen& m : memory_) {
      const double d = (m.circle.position_m - o.circle.position_m).norm();
      if (wall || m.wall) {
        if (wall == m.wall && d < 0.2) { m = seen; merged = true; break; }
        continue;
      }
      // Objects: a new sighting overlapping a remembered one replaces it (the latest view of that
      // face wins; growing a union would inflate the object).
      if (m.time != now && d < m.circle.radius_m + o.circle.radius_m) {
        m = seen;
        merged = true;
        break;
      }
    }
    if (!merged) memory_.push_back(seen);
  }
}

double Guidance::KeepOffWalls(const Eigen::Vector2d& p, double heading_rad, const std::vector<Obstacle>& passing,
                              double margin_m, double look_m, bool walls_along) const {
  // Along the cued line: for every remembered circle beside it (not dead ahead: that is an object
  // in the way, or the wall a turn is made at) that the body would pass closer than the margin, the
  // shortfall; the cue turns away by the larger shortfall on each side, the two sides netted.
  const Eigen::Vector2d u = Unit(heading_rad), n = LeftOf(u);
  double from_left = 0, from_right = 0;
  for (const Seen& m : memory_) {
    const Eigen::Vector2d r = m.circle.position_m - p;
    const double along = r.dot(u), lateral = r.dot(n);
    if (along < -0.3 || along > look_m) continue;
    if (std::abs(lateral) < 0.5 * m.circle.radius_m) continue;
    bool passed_object = false;
    for (const Obstacle& o : passing) passed_object |= (o.position_m - m.circle.position_m).norm() < o.radius_m;
    if (passed_object && along > 0.3) continue;  // ahead: the pass point already keeps it off
    const double gap = std::abs(lateral) - LateralRadius(m.circle, m.wall && walls_along) - options_.body_radius_m;
    const double need = margin_m - gap;
    if (need <= 0) continue;
    (lateral > 0 ? from_left : from_right) = std::max(lateral > 0 ? from_left : from_right, need);
  }
  const double net = std::clamp(from_right - from_left, -0.6, 0.6);  // > 0: turn left
  return WrapAngle(heading_rad + std::atan2(net, 1.0));
}

bool Guidance::PoseIsSure(const PoseEstimate& pose) const {
  if (!pose.valid) return false;
  // Resuming asks for a fifth more margin than holding on (no stop / carry on chatter at the limit).
  const double k = uncertain_ ? 0.8 : 1.0;
  // A heading known no better than max_heading_sd_deg is not sure, however well the position is.
  const double sd_heading = pose.covariance ? std::sqrt(std::max(0.0, (*pose.covariance)(2, 2))) : 0.0;
  if (sd_heading > k * options_.max_heading_sd_deg * M_PI / 180.0) return false;
  if (pose.confidence >= (uncertain_ ? options_.resume_confidence : options_.min_confidence)) return true;
  if (!pose.covariance) return false;
  // Sure where it matters on this leg: the heading, across the leg, and along it short of the goal.
  const Eigen::Vector2d p = pose.position_m;
  const Eigen::Vector2d goal_m = goals_[goal_].position_m;
  const Eigen::Vector2d from = goal_ > 0 ? goals_[goal_ - 1].position_m : (started_ ? leg_start_m_ : p);
  Eigen::Vector2d along = goal_m - from;
  if (along.norm() < 1e-6) along = goal_m - p;
  if (along.norm() < 1e-6) return false;
  along.normalize();
  const Eigen::Matrix2d P = pose.covariance->topLeftCorner<2, 2>();
  const Eigen::Vector2d across = LeftOf(along);
  const double sd_along = std::sqrt(std::max(0.0, along.dot(P * along)));
  const double sd_across = std::sqrt(std::max(0.0, across.dot(P * across)));
  return sd_across <= k * options_.max_cross_sd_m &&
         options_.along_sd_factor * sd_along / k + options_.reach_m < (goal_m - p).norm();
}

void Guidance::NewLeg() {
  best_goal_distance_m_ = 1e18;
  cue_filter_rad_.reset();
  pass_object_m_.reset();
  pass_lane_.reset();
  recover_until_.reset();
  door_closed_frames_ = 0;
}

GuidanceStep Guidance::Update(const PoseEstimate& pose, const std::vector<PerceivedObstacle>& obstacles,
                              std::chrono::nanoseconds now) {
  using std::chrono::duration;
  GuidanceStep step;
  const Eigen::Vector2d p = pose.position_m;
  double speed_mps = 0.0;
  bool jumped = false;
  if (last_pose_ && now > last_pose_->time) {
    const double dt = duration<double>(now - last_pose_->time).count();
    const double moved = (p - last_pose_->position_m).norm();
    speed_mps = moved / dt;
    // The estimate jumped (the localizer found the walker elsewhere: a kidnap, a relocation): the
    // leg, progress and passing state belong to where the walker was believed to be.
    jumped = moved > options_.jump_m + options_.max_walk_speed_mps * dt;
  }
  if (jumped && started_) {
    started_ = false;
    halting_ = turning_ = settling_ = false;
    halt_since_ = now;
    NewLeg();
  }
  last_pose_ = pose;
  last_pose_->time = now;
  if (finished()) {
    step.request.stop = true;
    step.goal_index = static_cast<int>(goal_);
    step.goal_m = goals_[goal_].position_m;
    return step;
  }
  // The first frame (and the first after a jump of the estimate), sure or not: begin at the end of
  // the route leg nearest the walker (the route starts at the start label's node, which may be
  // behind the walker or inside a room); near-ties go to the later leg. A walker away from that leg
  // (the leg starts at a door in a wall, say) walks from where they are, not back onto a line that
  // hugs the wall.
  if (!started_) {
    started_ = true;
    double best = 1e18;
    if (route_start_m_) {
      best = (Nearest(*route_start_m_, goals_[0].position_m, p) - p).norm();
      goal_ = 0;
    }
    for (size_t i = 0; i + 1 < goals_.size(); ++i) {
      const double d = (Nearest(goals_[i].position_m, goals_[i + 1].position_m, p) - p).norm();
      if (d <= best + 0.3) { best = std::min(best, d); goal_ = i + 1; }
    }
    leg_start_m_ = goal_ > 0 ? goals_[goal_ - 1].position_m : p;
    if (goal_ > 0 && (Nearest(leg_start_m_, goals_[goal_].position_m, p) - p).norm() > 0.5) leg_start_m_ = p;
    best_since_ = now;
  }
  // Fail-safe: no cue from a pose the localizer is not sure of.
  {
    if (!PoseIsSure(pose)) {
      if (!unsure_since_) unsure_since_ = now;
      const double unsure_s = duration<double>(now - *unsure_since_).count();
      // A lost frame or two on the way does not stop the walker; at the start nothing is cued
      // from a pose that was never sure.
      if (!uncertain_ && (unsure_s >= options_.uncertain_after_s || !ever_sure_)) {
        uncertain_ = true;
        step.events.push_back(Announce(Outcome::kPositionUncertain, ever_sure_ ? "" : "start"));
      }
      if (unsure_s >= options_.uncertain_give_up_s) {  // uncertain_ too: give_up_s >= after_s
        failed_ = true;
        outcome_ = Outcome::kCannotContinue;
        step.events.push_back(Announce(Outcome::kCannotContinue, "I do not know where you are"));
      }
    } else {
      unsure_since_.reset();
      ever_sure_ = true;
      look_target_rad_.reset();
      looks_done_ = 0;  // a later hold may look around again
      if (uncertain_) {
        uncertain_ = false;
        resuming_ = true;
        resume_from_m_ = p;
        // The walker may face anywhere after a hold (a look around, the heading found): a turn on
        // the spot first, and the hold is no lack of progress.
        turning_ = true;
        track_.clear();
        step.events.push_back(Announce(Outcome::kPositionFound, ""));
        best_since_ = now;  // the wait is not a lack of progress
      }
    }
    if (!uncertain_ && unsure_since_) {  // a lost frame or two: no cue from it
      step.unsure = true;
      step.goal_index = static_cast<int>(goal_);
      step.goal_m = goals_[goal_].position_m;
      step.cue_heading_rad = pose.heading_rad;
      return step;
    }
    if (uncertain_) {
      step.request.stop = true;
      step.uncertain = true;
      step.goal_index = static_cast<int>(goal_);
      step.goal_m = goals_[goal_].position_m;
      best_since_ = now;
      // A look around (see GuidanceOptions::look_around_after_s).
      if (!failed_) {
        const double held_s = duration<double>(now - *unsure_since_).count();
        if (!look_target_rad_ && looks_done_ < options_.look_arounds &&
            held_s >= options_.look_around_after_s * (looks_done_ + 1)) {
          look_target_rad_ = WrapAngle(pose.heading_rad + M_PI - 1e-3);  // to the left
          look_since_ = now;
          step.events.push_back(Announce(Outcome::kLookAround, ""));
        }
        if (look_target_rad_) {
          const double e = WrapAngle(*look_target_rad_ - pose.heading_rad);
          if (std::abs(e) < options_.turn_done_deg * M_PI / 180.0 ||
              duration<double>(now - look_since_).count() >= options_.look_around_max_s) {
            look_target_rad_.reset();
            ++looks_done_;
          } else {  // the turn-around pattern until the turn is done
            step.request.stop = false;
            step.request.heading_error_rad = std::copysign(M_PI - 1e-3, e);
          }
        }
      }
      return step;
    }
  }
  Remember(obstacles, now);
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
    leg_start_m_ = goals_[goal_].position_m;
    ++goal_;
    step.events.push_back(Announce(Outcome::kInstantGoalReached, goals_[goal_].what));
    if (turn > options_.sharp_turn_deg * M_PI / 180.0) {
      halting_ = true;
      halt_since_ = now;
    }
    NewLeg();
  }
  const GuidanceGoal& goal = goals_[goal_];
  const double d_goal = (goal.position_m - p).norm();
  const bool last_goal = goal_ + 1 == goals_.size();
  step.goal_index = static_cast<int>(goal_);
  step.goal_m = goal.position_m;
  // Arrival: stop inside arrive_m; announce once the walker stands still close enough. A walker who
  // stopped beyond (a late reaction carried them past) is guided back.
  if (last_goal && !settling_ && d_goal < options_.arrive_m) settling_ = true;
  if (settling_) {
    step.request.stop = true;
    if (speed_mps < 0.05) {
      if (d_goal < options_.arrive_m + options_.arrive_slack_m) {
        arrived_ = true;
        outcome_ = Outcome::kArrived;
        const std::string& what = goal.what;
        step.events.push_back(
            Announce(Outcome::kArrived, what.rfind("arrive at ", 0) == 0 ? what.substr(10) : what));
        return step;
      }
      settling_ = false;
      step.request.stop = false;
    } else {
      return step;
    }
  }
  // Landmarks passed: progress along the route is the goal's along distance minus what is left.
  const double along_m = goal.along_m - d_goal;
  while (next_landmark_ < landmarks_.size() && landmarks_[next_landmark_].along_m <= along_m) {
    const GuidanceLandmark& l = landmarks_[next_landmark_++];
    std::string what = (l.kind == "door" ? "room " : "") + l.label;
    if (l.position_m) {
      // The side is judged against the route's direction where the landmark lies (the leg whose
      // stretch of the route holds it), not the body's heading nor the line to a goal that may be
      // short or off to the side (the first goal at a door in the wall).
      Eigen::Vector2d dir = goal.position_m - leg_start_m_;
      for (size_t i = 1; i < goals_.size(); ++i) {
        const Eigen::Vector2d seg = goals_[i].position_m - goals_[i - 1].position_m;
        if (goals_[i].along_m >= l.along_m && seg.norm() > 1e-6) { dir = seg; break; }
      }
      const Eigen::Vector2d to = *l.position_m - p;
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
    outcome_ = Outcome::kCannotContinue;
    step.events.push_back(Announce(Outcome::kCannotContinue, "no progress towards " + goal.what));
    step.request.stop = true;
    return step;
  }
  // A door ahead that is walled up: seen from in front of it, its centre and both sides of it are
  // covered by wall (an open door leaves at least its middle free). Held for a third of a second.
  if (goal.what.rfind("door of", 0) == 0 && d_goal < options_.door_check_m && goal_ + 1 < goals_.size()) {
    const Eigen::Vector2d axis = (goals_[goal_ + 1].position_m - goal.position_m).normalized();
    const Eigen::Vector2d across = LeftOf(axis);
    const double bearing = std::abs(WrapAngle(Heading(goal.position_m - p) - pose.heading_rad));
    auto covered = [&](const Eigen::Vector2d& q) {
      for (const PerceivedObstacle& o : obstacles) {
        if ((o.circle.position_m - q).norm() < o.circle.radius_m) return true;
      }
      return false;
    };
    const bool closed = bearing < 20.0 * M_PI / 180.0 && covered(goal.position_m) &&
                        covered(goal.position_m + 0.2 * across) && covered(goal.position_m - 0.2 * across);
    door_closed_frames_ = closed ? door_closed_frames_ + 1 : 0;
    if (door_closed_frames_ >= 10) {
      failed_ = true;
      outcome_ = Outcome::kNoRoute;
      step.events.push_back(Announce(Outcome::kNoRoute, "The " + goal.what + " is closed."));
      step.request.stop = true;
      return step;
    }
  }
  // The current leg (leg start -> goal) and where the walker is along it.
  const Eigen::Vector2d a = leg_start_m_, ab = goal.position_m - a;
  const double len = ab.norm();
  const double t_along = len > 1e-6 ? std::clamp((p - a).dot(ab) / len, 0.0, len) : 0.0;
  // Objects in the way (walls are long components; the route keeps to the corridor, so only objects
  // are steered round): remembered ones near the segment from the walker to the goal.
  const Eigen::Vector2d dir = (goal.position_m - p) / std::max(d_goal, 1e-9), left = LeftOf(dir);
  // Remembered objects are grouped (circles touching or overlapping: the faces of one object, cut
  // into pieces, seen from several places) into one circle round each group. A piece whose centre
  // lies inside a remembered wall circle is that wall, seen in part.
  std::vector<Obstacle> objects, others;
  {
    std::vector<const Obstacle*> pieces;
    for (const Seen& m : memory_) {
      // Walls enter the gaps beside an object with the depth they really have (LateralRadius).
      const Obstacle thin{m.circle.position_m, LateralRadius(m.circle, true)};
      if (m.wall) { others.push_back(thin); continue; }
      bool in_wall = false;
      for (const Seen& w : memory_) {
        in_wall |= w.wall && (w.circle.position_m - m.circle.position_m).norm() < w.circle.radius_m;
      }
      if (in_wall) others.push_back(thin); else pieces.push_back(&m.circle);
    }
    const int n = static_cast<int>(pieces.size());
    std::vector<int> group(n);
    for (int i = 0; i < n; ++i) group[i] = i;
    std::function<int(int)> root = [&](int i) { return group[i] == i ? i : group[i] = root(group[i]); };
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if ((pieces[i]->position_m - pieces[j]->position_m).norm() < pieces[i]->radius_m + pieces[j]->radius_m + 0.1) {
          group[root(i)] = root(j);
        }
      }
    }
    for (int g = 0; g < n; ++g) {
      if (root(g) != g) continue;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      int count = 0;
      for (int i = 0; i < n; ++i) {
        if (root(i) == g) { c += pieces[i]->position_m; ++count; }
      }
      c /= count;
      double r = 0;
      for (int i = 0; i < n; ++i) {
        if (root(i) == g) r = std::max(r, (pieces[i]->position_m - c).norm() + pieces[i]->radius_m);
      }
      objects.push_back({c, r});
    }
  }
  // In the way means reaching into the body's sweep along the leg (the route's line, which keeps to
  // the middle of the corridor), not along the walker's own line: a walker who has moved over to
  // pass an object would otherwise find the wall beside them in the way.
  const Eigen::Vector2d leg_dir = len > 1e-6 ? Eigen::Vector2d(ab / len) : dir;
  const Eigen::Vector2d leg_left = LeftOf(leg_dir);
  std::vector<Obstacle> in_way;
  std::optional<Obstacle> ahead;
  double ahead_along = 1e18;
  for (const Obstacle& o : objects) {
    const Eigen::Vector2d r = o.position_m - p;
    const double along = r.dot(dir);
    const double off_leg = std::abs((o.position_m - a).dot(LeftOf(leg_dir)));
    if (along <= -0.3 || along > d_goal || off_leg > o.radius_m + options_.body_radius_m + options_.corridor_gate_m) {
      others.push_back(o);
      continue;
    }
    in_way.push_back(o);
    // Passed round only when in front of the body (a door jamb beside the walker is not).
    if (along - o.radius_m > 0.3 && along < ahead_along) { ahead_along = along; ahead = o; }
  }
  step.obstacles_in_way = static_cast<int>(in_way.size());
  // The side round the nearest object ahead: the wider free gap between it and what lies beside it.
  if (ahead) {
    const Eigen::Vector2d rc = ahead->position_m - p;
    const double oa = rc.dot(dir), ol = rc.dot(left), orad = ahead->radius_m;
    // [0] right, [1] left: the free width seen beside the object; a side where nothing was seen
    // counts as just wide enough when choosing it, and as open when placing the lane in it.
    double gap[2] = {0.6, 0.6}, seen_gap[2] = {1e9, 1e9};
    auto narrow = [&](const Obstacle& w) {
      const Eigen::Vector2d r = w.position_m - p;
      const double wa = r.dot(dir), wl = r.dot(left);
      if (std::abs(wa - oa) > orad + w.radius_m + 0.2) return;
      const double g = std::abs(wl - ol) - w.radius_m - orad;
      const int i = wl > ol ? 1 : 0;
      gap[i] = std::min(gap[i], g);
      seen_gap[i] = std::min(seen_gap[i], g);
    };
    for (const Obstacle& w : others) narrow(w);
    for (const Obstacle& w : in_way) {
      if ((w.position_m - ahead->position_m).norm() > 1e-9) narrow(w);
    }
    // The leg runs down the middle of the corridor: an object off it leaves more room on the leg's
    // side, which is taken when the body fits there; an object on the leg goes to the wider gap.
    const double fits = 2.0 * options_.body_radius_m + 0.05;
    const double off_leg = (ahead->position_m - a).dot(leg_left);  // > 0: object left of the leg
    const int leg_side = off_leg > 0 ? -1 : 1;
    int side = gap[1] >= gap[0] ? 1 : -1;
    if (std::abs(off_leg) > 0.1 && gap[leg_side > 0 ? 1 : 0] >= fits) side = leg_side;
    if (pass_object_m_ && (*pass_object_m_ - ahead->position_m).norm() < 1.0 && pass_side_ != 0) {
      const double kept = gap[pass_side_ > 0 ? 1 : 0], other = gap[pass_side_ > 0 ? 0 : 1];
      side = other > kept + 0.4 ? -pass_side_ : pass_side_;
    }
    pass_object_m_ = ahead->position_m;
    pass_side_ = side;
    // The lane runs through the middle of the gap, at least 5 cm and at most pass_margin_m
    // between body and object.
    const double g = seen_gap[side > 0 ? 1 : 0];
    const double off = orad + std::clamp(0.5 * g, options_.body_radius_m + 0.05,
                                         options_.body_radius_m + options_.pass_margin_m);
    // The pass lane: parallel to the leg through the middle of the chosen gap, kept within
    // `max_lane_m` of the leg (an object seen merged with a wall looks big).
    const double lane_m = (ahead->position_m + side * off * left - a).dot(leg_left);
    pass_lane_ = PassLane{ahead->position_m, orad, std::clamp(lane_m, -options_.max_lane_m, options_.max_lane_m)};
  }
  // The lane is held until the body is past the object: turning back while beside it (it is then
  // out of the camera's view, and no longer "ahead") would sweep the body's back half into it.
  if (pass_lane_ && (p - pass_lane_->object_m).dot(leg_dir) > pass_lane_->radius_m + options_.body_radius_m + 0.2) {
    pass_lane_.reset();
  }
  // Lane keeping. The walker feels a cue only after a reaction time and then turns by whole motor
  // angles, so the sideways drift over `reaction_s` is anticipated: the lateral error is taken where
  // the walker will be when a cue sent now takes effect. That is the damping that keeps a late,
  // coarse correction from overshooting into a wall-to-wall weave. The cued line crosses toward the
  // lane (the leg, or the pass lane round an object) at most `max_approach_deg` steeply; near the
  // end of the leg the walker is steered at the goal itself.
  const double drift_m = options_.reaction_s * speed_mps * Unit(pose.heading_rad).dot(leg_left);
  const double lateral_error_m = (p - a).dot(leg_left) + drift_m - (pass_lane_ ? pass_lane_->offset_m : 0.0);
  const bool lane_mode = len > 1e-6 && (pass_lane_ || t_along + options_.carrot_m < len);
  const auto t0 = std::chrono::steady_clock::now();
  WalkerState start;
  start.position_m = p;
  start.heading_rad = pose.heading_rad;
  start.speed_mps = speed_mps;
  // Within carrot_m of the leg's end (doors, turns, the destination) the walker is steered at the
  // goal from where they are: a metre of predicted drift would swing the bearing to a goal that close.
  double cue_heading = Heading(goal.position_m - p);
  if (lane_mode) {
    const double look = pass_lane_ ? options_.lane_look_m : options_.carrot_m;
    const double max_approach = options_.max_approach_deg * M_PI / 180.0;
    cue_heading = Heading(leg_dir) + std::clamp(std::atan2(-lateral_error_m, look), -max_approach, max_approach);
  }
  if (!in_way.empty()) {
    // The predicted walk to the goal among the objects in the way, cued when no pass lane is held
    // (objects beside the walker). With a lane the walker is cued along it instead: the
    // prediction's first metre turns too gently for a belt that stays silent below its deadband,
    // and the side is already chosen.
    const Eigen::Vector2d aim =
        pass_lane_ ? Eigen::Vector2d(p + options_.lane_look_m * Unit(cue_heading)) : goal.position_m;
    const PathPrediction pred = PredictPath(model_, start, aim, in_way, options_.prediction);
    if (!pass_lane_) cue_heading = pred.cue_heading_rad;
    step.predicted = true;
  }
  step.prediction_ms = std::chrono::steady_clock::now() - t0;
  if (ahead && ahead_along - ahead->radius_m < options_.obstacle_met_m &&
      (!last_obstacle_message_ || duration<double>(now - *last_obstacle_message_).count() > 5.0)) {
    last_obstacle_message_ = now;
    step.events.push_back(Announce(Outcome::kObstacleMet, pass_side_ > 0 ? "left" : "right"));
  }
  // Stuck: moved less than stuck_move_m over the window (a halt or a turn on the spot does not
  // count). The walker is steered back toward the leg, or back along it when on it, and the other
  // side of the object ahead is tried.
  if (halting_ || turning_) track_.clear();
  track_.emplace_back(now, p);
  while (track_.size() > 1 && duration<double>(now - track_[1].first).count() >= options_.stuck_recover_s) {
    track_.erase(track_.begin());
  }
  if (!recover_until_ && duration<double>(now - track_.front().first).count() >= options_.stuck_recover_s &&
      (p - track_.front().second).norm() < options_.stuck_move_m) {
    recover_until_ = now + std::chrono::duration_cast<std::chrono::nanoseconds>(duration<double>(options_.recover_s));
    const Eigen::Vector2d q = Nearest(leg_start_m_, goal.position_m, p);
    recover_target_m_ = (q - p).norm() > 0.35 ? Eigen::Vector2d(q + 0.3 * leg_dir) : Eigen::Vector2d(q - 1.0 * leg_dir);
    if (pass_side_ != 0) pass_side_ = -pass_side_;
    track_.clear();
    cue_filter_rad_.reset();
  }
  if (recover_until_) {
    if (now >= *recover_until_ || (recover_target_m_ - p).norm() < 0.3) {
      recover_until_.reset();
    } else {
      cue_heading = Heading(recover_target_m_ - p);
    }
  }
  // Walls are looked for along the cued line only as far as it runs before it meets the lane: the
  // walker is turned onto the lane there, and does not walk on toward the wall beyond.
  double wall_look_m = options_.wall_look_m;
  if (lane_mode && !recover_until_) {
    const double toward = std::abs(std::sin(WrapAngle(cue_heading - Heading(leg_dir))));
    if (toward > 1e-3) wall_look_m = std::min(wall_look_m, std::abs(lateral_error_m) / toward + 0.5);
  }
  // Following a lane, the walls beside it run along it and reach only their depth toward the
  // walker; at a door or a turn they may run across the way, and count with their whole pieces.
  cue_heading = KeepOffWalls(p, cue_heading, in_way, options_.wall_margin_m, wall_look_m, lane_mode);
  // A low-pass on the cue: an object or a wall piece that comes and goes from one frame to the next
  // must not jerk the belt (the policy holds each command for a while). Reset at each new leg.
  if (cue_filter_rad_ && last_cue_time_ && options_.cue_smoothing_s > 0) {
    const double dt = duration<double>(now - *last_cue_time_).count();
    const double alpha = 1.0 - std::exp(-std::max(dt, 0.0) / options_.cue_smoothing_s);
    cue_heading = WrapAngle(*cue_filter_rad_ + alpha * WrapAngle(cue_heading - *cue_filter_rad_));
  }
  cue_filter_rad_ = cue_heading;
  last_cue_time_ = now;
  step.cue_heading_rad = cue_heading;
  step.request.heading_error_rad = WrapAngle(cue_heading - pose.heading_rad);
  step.request.caution = last_goal && d_goal < options_.caution_m;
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
  // After a hold, a cue the walker can feel sets them off again.
  if (jumped) resume_from_m_ = p;
  if (resuming_ && (p - resume_from_m_).norm() > options_.resume_moved_m) resuming_ = false;
  if (resuming_ && !step.request.stop) {
    const double e = step.request.heading_error_rad;
    step.request.heading_error_rad = std::copysign(std::max(std::abs(e), options_.resume_cue_deg * M_PI / 180.0), e);
  }
  return step;
}

}  // namespace navstack
