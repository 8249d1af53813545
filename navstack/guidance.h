// Guidance: from the route, the pose estimate and the perceived obstacles to the belt's cue and the
// spoken messages.
//
// Typed outcomes (route started, instant goal reached, landmark passed, obstacle met, arrived, no
// route, cannot continue) are mapped in ONE place, `Announce`, to a belt pattern and a message. The
// heading to cue comes from pure pursuit along the current leg and, with objects in the way, from the
// Fajen-Warren prediction (fajen_warren.h, PredictPath) of the walker's path among them. An object is
// in the way when it reaches into the body's sweep along the leg (walls, long components, and pieces
// lying inside a remembered wall are not). At sharp turns the walker is stopped first, then cued onto
// the new leg. The first leg starts where the walker is when they are away from the route.
//
// Around an object in front of the walker the side is chosen from the free gaps between it and what
// was perceived beside it (walls, other objects): the side the leg lies on (the corridor's middle)
// when the body fits there, else the wider gap; the choice is kept for that object unless the other
// side becomes clearly wider. The pass lane runs parallel to the leg through the middle of that gap
// and is held until the body is past the object (beside it, the object is out of the camera's view).
// Wall pieces count with the depth they really reach off the wall's face, not their circles' radius.
// Lane keeping (the leg's line, or the pass lane): the walker feels a cue only after a reaction time
// and turns by whole motor angles with an error, so the cued heading crosses toward the lane from
// where the walker will be `reaction_s` from now (their sideways drift anticipated: the damping that
// stops a late correction from becoming a wall-to-wall weave), at most `max_approach_deg` steeply,
// over `carrot_m` (`lane_look_m` for a pass lane). Near the end of the leg it points at the goal.
// Walls are kept off: where the cued line would pass a perceived wall or object closer than
// `wall_margin_m` before it meets the lane, the cue is turned away from it. What was seen in the
// last `memory_s` is remembered in the world frame, so that a wall or an object beside the walker,
// outside the camera's view, still counts. An optional low-pass on the cue (`cue_smoothing_s`, off
// by default: the belt policy smooths already, and each lag feeds the weave) steadies pieces that
// come and go from one frame to the next.
//
// Progress: a walker that has moved less than `stuck_move_m` in `stuck_recover_s` (not while halted
// at a turn) is steered back: first toward the route leg (or back along it when already on it), and
// the side chosen round the object ahead is switched. With no progress toward the goal for `stuck_s`
// the run ends with kCannotContinue. A door on the route that is perceived closed (a wall across its
// gap, seen from in front of it) ends the route with kNoRoute. `outcome()` gives the typed end.
//
// Arrival: inside `arrive_m` of the destination the walker is stopped; only once they stand still
// within `arrive_m + arrive_slack_m` is the arrival announced. A walker who overshot (a late reaction)
// is cued back. Within `caution_m` of the destination the cues ask the walker to slow down.
//
// Frames: world plane, metres, headings counter-clockwise from +x. Not thread-safe.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "belt_model/cue_policy.h"
#include "navstack/fajen_warren.h"
#include "navstack/localization.h"
#include "navstack/obstacle_perception.h"

namespace navstack {

enum class Outcome {
  kRouteStarted,
  kInstantGoalReached,
  kLandmarkPassed,
  kObstacleMet,
  kArrived,
  kNoRoute,
  kCannotContinue,
  kPositionUncertain,  // the localizer is not sure where the walker is: stop pattern until it is
  kPositionFound,      // ... and is again
  kLookAround,         // held and not sure: the walker is asked to turn around on the spot
};
const char* OutcomeName(Outcome outcome);  // "route_started", "instant_goal_reached", ...

struct GuidanceEvent {
  Outcome outcome = Outcome::kRouteStarted;
  std::string detail;   // for the log: goal, landmark, reason
  std::string message;  // what is spoken (never empty)
  bool stop_belt = false;  // the belt shows the stop pattern for this outcome
};

// The one mapping from outcomes to messages and belt patterns. `detail` names what the outcome is
// about: the destination, the goal's description, "room 605 on your left", "left", a reason.
GuidanceEvent Announce(Outcome outcome, const std::string& detail);

struct GuidanceGoal {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  std::string what;   // "turn left", "door of 605", "arrive at 605"
  double along_m = 0.0;
};

struct GuidanceLandmark {
  std::string kind;   // "door" (another room's door) or "landmark"
  std::string label;
  double along_m = 0.0;
  std::optional<Eigen::Vector2d> position_m;
};

struct GuidanceOptions {
  double reach_m = 0.7;           // (0, 5]: an instant goal counts as reached this close
  double arrive_m = 0.6;          // (0, 5]: the destination counts as reached this close
  double sharp_turn_deg = 60.0;   // (0, 180]: stop the walker before turning more than this
  double halt_s = 0.8;            // [0, 10]: minimum stop at a sharp turn
  double carrot_m = 2.0;          // (0, 20]: pure-pursuit look-ahead along the current leg
  double turn_cue_deg = 80.0;     // (0, 180]: after a halt, turns are cued at least this far to the side
  double turn_done_deg = 25.0;    // (0, 90]: ... until the heading error is below this
  double halt_lead_m = 0.15;      // [0, 3]: a sharp turn counts as reached this much earlier
  double body_radius_m = 0.25;    // >= 0
  double corridor_gate_m = 0.0;   // >= 0: objects this far beyond body + own radius from the
                                  // current route leg's line are not in the way
  double max_object_extent_m = 1.2;  // > 0: perceived components longer than this are walls
  double obstacle_met_m = 2.0;    // (0, 10]: announce an obstacle in the way this close
  double stuck_s = 20.0;          // (0, 600]: no progress to the goal this long -> cannot continue
  double stuck_recover_s = 3.0;   // (0, stuck_s]: moved less than stuck_move_m this long -> steer back
  double stuck_move_m = 0.3;      // (0, 5]
  double recover_s = 2.5;         // (0, 30]: how long the walker is steered back
  double wall_margin_m = 0.2;     // [0, 1]: wanted gap between body and walls beside the cued line
  double wall_look_m = 1.8;       // (0, 10]: walls this far ahead along the cued line are kept off
  double memory_s = 3.0;          // [0, 30]: perceived obstacles are remembered this long
  double cue_smoothing_s = 0.0;   // [0, 5]: time constant of a low-pass on the cued heading (off:
                                  // every lag in the loop is a wall-to-wall weave waiting)
  double lane_look_m = 1.5;       // (0, 10]: look-ahead toward the pass lane round an object
  double max_lane_m = 0.6;        // [0, 5]: the pass lane keeps this close to the route leg
  double pass_margin_m = 0.35;    // [0, 2]: most extra room kept between body and the object passed
  double reaction_s = 1.3;        // [0, 3]: from a cue sent to the walker's new heading (the belt's
                                  // smoothing and hold, reaction, turning): the sideways drift over it
                                  // is anticipated
  double max_approach_deg = 25.0; // (0, 90]: the cued line crosses toward the lane at most this steeply
  double arrive_slack_m = 0.25;   // [0, 2]: a stopped walker this far beyond arrive_m has arrived
  double caution_m = 2.5;         // [0, 10]: cues ask to slow down this close to the destination
  double door_check_m = 2.5;      // [0, 10]: a door this close ahead is checked for being closed
  // Fail-safe: a pose that is not sure gets no cue (the belt is silent: a walker keeps on, a halted
  // one stays halted); not sure for uncertain_after_s, it stops the walker with the stop pattern,
  // said once; cues resume when it is sure again. Sure: valid, its heading sd (with a covariance) at
  // most max_heading_sd_deg, and either its confidence at least min_confidence (resume_confidence to
  // resume), or, with a covariance, sure where it matters on a corridor leg: sd across the leg at
  // most max_cross_sd_m, and along it small against the way left to the goal (along_sd_factor sd short of it: the walker
  // is not led past a turn or a door the pose cannot place). Not sure for uncertain_give_up_s:
  // cannot continue. Confident wrong guidance is the failure that matters most.
  double min_confidence = 0.5;     // [0, 1]
  double resume_confidence = 0.6;  // [min_confidence, 1]
  double uncertain_after_s = 0.5;  // [0, 10]: a lost frame or two does not stop the walker
  double max_heading_sd_deg = 8.0; // (0, 90]
  double max_cross_sd_m = 0.3;     // (0, 5]
  double along_sd_factor = 3.0;    // [0, 20]
  double uncertain_give_up_s = 40.0;  // [uncertain_after_s, 600]
  // A held walker (at the start the pose has never been sure: a spoken start label gives metres and
  // no heading; on the way, a contact or a view of one wall leaves it unsure) is, after
  // look_around_after_s of the hold, asked to turn around on the spot (the turn-around pattern,
  // then the stop pattern once the estimate has turned by 180 - turn_done_deg, or after
  // look_around_max_s: an odometry that lost the turn does not turn the estimate), so that the
  // cameras see the other way; at most look_arounds times a hold.
  double look_around_after_s = 2.0;  // [0, 60]
  int look_arounds = 2;              // [0, 4]
  double look_around_max_s = 6.0;    // [1, 60]
  // A walker the stop pattern halted stays halted under a silent belt: after a hold the cue is at
  // least this far to the side until the estimate has moved resume_moved_m.
  double resume_cue_deg = 20.0;      // (0, 90]
  double resume_moved_m = 0.3;       // (0, 3]
  // An estimate that moves farther than jump_m + max_walk_speed_mps x the step between two updates
  // (the localizer found the walker elsewhere) starts guidance afresh from the leg nearest it.
  double jump_m = 1.0;             // (0, 100]
  double max_walk_speed_mps = 2.5; // (0, 20]
  FajenWarrenOptions model;       // the walker as the stack predicts them
  PredictionOptions prediction;
  void Validate() const;          // throws wf::InputError naming the field (guidance.*)
};

struct GuidanceStep {
  belt_model::CueRequest request;
  std::vector<GuidanceEvent> events;
  int goal_index = 0;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
  double cue_heading_rad = 0.0;   // world heading the belt points the walker to
  bool uncertain = false;         // stopped by the fail-safe (the pose is not sure)
  bool unsure = false;            // not sure, within uncertain_after_s: the belt is left silent
  int obstacles_in_way = 0;
  bool predicted = false;
  std::chrono::duration<double, std::milli> prediction_ms{0};
};

class Guidance {
 public:
  // `route_start_m`: where the route begins (its start node, in metres), so that a walker on the leg
  // into the first instant goal is guided to it; without it the first leg considered is goal 0 to 1.
  Guidance(std::vector<GuidanceGoal> goals, std::vector<GuidanceLandmark> landmarks,
           const GuidanceOptions& options = {}, std::optional<Eigen::Vector2d> route_start_m = std::nullopt);
  // One frame. `obstacles` as perceived now.
  GuidanceStep Update(const PoseEstimate& pose, const std::vector<PerceivedObstacle>& obstacles,
                      std::chrono::nanoseconds now);
  bool arrived() const { return arrived_; }
  bool failed() const { return failed_; }
  const GuidanceOptions& options() const { return options_; }
  bool finished() const { return arrived_ || failed_; }
  // How the route ended: kArrived, kCannotContinue or kNoRoute (a door found closed); nullopt while
  // it runs.
  std::optional<Outcome> outcome() const { return outcome_; }
  const std::vector<GuidanceGoal>& goals() const { return goals_; }

 private:
  void Remember(const std::vector<PerceivedObstacle>& obstacles, std::chrono::nanoseconds now);
  // Progress, smoothing, passing and door-check state of a leg, reset when a new one begins.
  void NewLeg();
  // The fail-safe's test (GuidanceOptions::min_confidence and after): may guidance cue from `pose`?
  bool PoseIsSure(const PoseEstimate& pose) const;
  // `heading_rad` turned away from remembered walls and objects the body would pass too close.
  // Walls are looked for `look_m` ahead along the cued line; with `walls_along` they run along it
  // (their pieces count with their depth only, LateralRadius).
  double KeepOffWalls(const Eigen::Vector2d& p, double heading_rad, const std::vector<Obstacle>& passing,
                      double margin_m, double look_m, bool walls_along) const;

  std::vector<GuidanceGoal> goals_;
  std::optional<Eigen::Vector2d> route_start_m_;
  std::vector<GuidanceLandmark> landmarks_;
  GuidanceOptions options_;
  FajenWarrenModel model_;
  size_t goal_ = 0;
  bool started_ = false;
  size_t next_landmark_ = 0;
  bool arrived_ = false, failed_ = false;
  std::optional<Outcome> outcome_;
  bool halting_ = false;
  bool turning_ = false;
  std::chrono::nanoseconds halt_since_{0};
  std::optional<PoseEstimate> last_pose_;
  double best_goal_distance_m_ = 1e18;
  std::chrono::nanoseconds best_since_{0};
  bool uncertain_ = false;  // the fail-safe holds the walker
  bool ever_sure_ = false;  // the pose has been sure once (the start is behind)
  std::optional<double> look_target_rad_;  // a look around under way: the heading it turns to
  int looks_done_ = 0;
  std::chrono::nanoseconds look_since_{0};  // when the look around under way began
  bool resuming_ = false;  // the hold is over and the walker has not set off yet ...
  Eigen::Vector2d resume_from_m_ = Eigen::Vector2d::Zero();  // ... from here
  std::optional<std::chrono::nanoseconds> unsure_since_;
  std::optional<std::chrono::nanoseconds> last_obstacle_message_;
  // Where the current leg starts: the previous goal, or the walker's start when away from the route.
  Eigen::Vector2d leg_start_m_ = Eigen::Vector2d::Zero();
  // Remembered obstacles (world frame), one per 0.2 m cell, the latest sighting.
  struct Seen {
    Obstacle circle;
    bool wall = false;
    std::chrono::nanoseconds time{0};
  };
  std::vector<Seen> memory_;
  // The side chosen round the object ahead (+1 left of the line to the goal, -1 right).
  std::optional<Eigen::Vector2d> pass_object_m_;
  int pass_side_ = 0;
  // The lane round the object being passed: its offset from the leg's line (> 0 left), held until
  // the body is past the object.
  struct PassLane {
    Eigen::Vector2d object_m = Eigen::Vector2d::Zero();
    double radius_m = 0.0;
    double offset_m = 0.0;
  };
  std::optional<PassLane> pass_lane_;
  // Progress window and recovery.
  std::vector<std::pair<std::chrono::nanoseconds, Eigen::Vector2d>> track_;
  std::optional<std::chrono::nanoseconds> recover_until_;
  Eigen::Vector2d recover_target_m_ = Eigen::Vector2d::Zero();
  bool settling_ = false;
  std::optional<double> cue_filter_rad_;
  std::optional<std::chrono::nanoseconds> last_cue_time_;
  int door_closed_frames_ = 0;
};

}  // namespace navstack
