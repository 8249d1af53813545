// The navigation stack's loop body, the same on the rig and in the simulator: each Step() takes one
// RGB-D frame, localises, perceives obstacles, predicts and guides, drives the belt through the cue
// policy and speaks through the speech sink. It sees only interfaces (sensors::RgbdSource,
// belt_model::Belt, SpeechSink, Localizer) and the parsed schema, never the plan's truth.
//
// Frame: the schema is in plan pixels; the stack localises and guides in plan metres, the frame
// `PlanRegistration::PlanMetres` makes from the plan's scale (the user's, or the parser's estimate)
// and the image: x = u s, y = (rows - 1 - v) s. Nothing of the simulator's world frame reaches the
// stack; a harness that scores it maps plan metres to its own world (issue #13 section 0).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "belt_model/belt.h"
#include "belt_model/cue_policy.h"
#include "navstack/guidance.h"
#include "navstack/localization.h"
#include "navstack/obstacle_perception.h"
#include "navstack/route.h"
#include "navstack/schema.h"
#include "navstack/speech.h"
#include "sensors/rgbd_source.h"

namespace navstack {

struct PlanRegistration {
  Eigen::Affine2d T_world_plan = Eigen::Affine2d::Identity();  // plan pixels -> the stack's metres
  std::string description;  // how it was obtained, for every output
  Eigen::Vector2d ToWorld(const Eigen::Vector2d& px) const { return T_world_plan * px; }
  // Plan metres: x = u m_per_px, y = (image_rows - 1 - v) m_per_px (y up, origin at the bottom-left
  // pixel). Throws wf::InputError unless m_per_px > 0 and image_rows >= 1.
  static PlanRegistration PlanMetres(double m_per_px, int image_rows);
};

// Where a start label puts the walker, plan pixels: the door of a room ("leaving room 610"), else
// the labelled node; of same-named landmarks (two EXITs) the one nearest `near_px`, the one
// Navigator::Start routes from. nullopt when the schema has no such label.
std::optional<Eigen::Vector2d> StartPlacePx(const Schema& schema, const std::string& label,
                                            const Eigen::Vector2d& near_px);

struct NavigatorOptions {
  ObstaclePerceptionOptions perception;
  GuidanceOptions guidance;
  RouteOptions route;
  double min_goal_spacing_m = 1.0;  // [0, 5]: goals closer than this to the last kept one are merged
  double recue_s = 1.2;             // (0, 10]: a side cue held this long while still off course ...
  double recue_error_deg = 25.0;    // ... by more than this is interrupted once and sent again
  double door_approach_m = 1.3;     // (0, 3]: approach goal this far in front of a door
  void Validate() const;
};

struct TimedEvent {
  std::chrono::nanoseconds time{0};
  GuidanceEvent event;
};

struct NavigatorStep {
  std::chrono::nanoseconds time{0};
  PoseEstimate estimate;
  GuidanceStep guidance;
  std::vector<PerceivedObstacle> obstacles;
  belt_model::BeltCommand command;  // the belt's command after this step
  using Ms = std::chrono::duration<double, std::milli>;
  Ms source_ms{0}, localization_ms{0}, perception_ms{0}, prediction_ms{0}, guidance_ms{0};
};

class Navigator {
 public:
  // Every reference must outlive the navigator.
  Navigator(const Schema& schema, const PlanRegistration& registration, sensors::RgbdSource& source,
            Localizer& localizer, belt_model::Belt& belt, belt_model::CuePolicy& policy, SpeechSink& speech,
            const NavigatorOptions& options = {});

  // Plans the route between two labels of the schema and announces it (route started, or no route:
  // a typed outcome, spoken, the belt stopped). Returns the route. When several nodes carry the label
  // `from` (two EXITs), `near_m` (where localisation puts the walker now) picks the nearest one.
  const Route& Start(const std::string& from, const std::string& to, std::chrono::nanoseconds now,
                     std::optional<Eigen::Vector2d> near_m = std::nullopt);
  // One frame: nullopt at the end of the stream or when no route was started.
  std::optional<NavigatorStep> Step();

  bool finished() const { return !guidance_ || guidance_->finished(); }
  bool arrived() const { return guidance_ && guidance_->arrived(); }
  // The typed end of the route (guidance.h): nullopt while it runs or when none was started.
  std::optional<Outcome> outcome() const { return guidance_ ? guidance_->outcome() : std::nullopt; }
  const Route& route() const { return route_; }
  const std::vector<GuidanceGoal>& goals_m() const;
  // Events since the last call (they are also spoken).
  std::vector<TimedEvent> TakeEvents();
  const PlanRegistration& registration() const { return registration_; }
  std::string localization_mode() const { return localizer_.mode(); }

 private:
  void Emit(const GuidanceEvent& e, std::chrono::nanoseconds now);

  Schema schema_;  // a copy: Start() may rename duplicate start labels
  PlanRegistration registration_;
  sensors::RgbdSource& source_;
  Localizer& localizer_;
  belt_model::Belt& belt_;
  belt_model::CuePolicy& policy_;
  SpeechSink& speech_;
  NavigatorOptions options_;
  ObstaclePerception perception_;
  Route route_;
  std::optional<Guidance> guidance_;
  std::vector<TimedEvent> events_;
  long last_changes_ = -1;
  std::chrono::nanoseconds cue_since_{0};
};

}  // namespace navstack
