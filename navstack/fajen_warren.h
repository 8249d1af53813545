// The Fajen-Warren behavioural-dynamics model of human steering (Fajen & Warren 2003), used twice:
// as the locomotion of the simulated walker (sim/avatar.h) and as the stack's prediction of the path a
// person will walk among the obstacles known now.
//
// Heading dynamics (angles in radians, distances in metres, time in seconds):
//   theta'' = -b theta' - k_g (theta - psi_g)(exp(-c1 d_g) + c2)
//             + sum_i k_o (theta - psi_oi) exp(-c3 |theta - psi_oi|) exp(-c4 d_oi)
// theta is the walker's heading, psi_g / d_g the goal's bearing and distance, psi_oi / d_oi those of
// obstacle i. Every angle difference is wrapped to (-pi, pi]. Obstacles are circles: psi_o is the
// bearing of the centre, d_o the distance from the walker's centre to the circle's edge (>= 0), so a
// point obstacle (radius 0) is the published model.
//
// Frame: a 2-D world plane, x and y in metres, heading measured counter-clockwise from +x (positive =
// turning left). Pure computation on Eigen; no simulator types. Thread-safe: the model is immutable.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "belt_model/belt_geometry.h"

namespace navstack {

struct FajenWarrenOptions {
  // Published constants of Fajen & Warren (2003).
  double b = 3.25;     // damping, 1/s
  double k_g = 7.50;   // goal stiffness, 1/s^2
  double c1 = 0.40;    // goal distance decay, 1/m
  double c2 = 0.40;    // goal stiffness floor at large distance
  double k_o = 198.0;  // obstacle gain, 1/s^2
  double c3 = 6.5;     // obstacle angular decay, 1/rad
  double c4 = 0.8;     // obstacle distance decay, 1/m
  // Walking speed: constant per person, reduced linearly to `min_speed_mps` inside `slow_down_m` of
  // the goal; the walker stops inside `goal_tolerance_m` and on a stop cue.
  double speed_mps = 1.2;          // (0, 3]
  double min_speed_mps = 0.3;      // (0, speed_mps]
  double slow_down_m = 1.0;        // >= 0
  double goal_tolerance_m = 0.25;  // > 0
  // Not in the published model: the fastest turn on the spot (a stop with the heading still
  // changing), rad/s; 0 = no limit. The simulated walker sets it from its profile (a person turns
  // on the spot at about a half turn in two seconds, not the model's 200 deg/s toward a goal behind).
  double max_turn_on_spot_rad_s = 0.0;  // >= 0
  // Fixed integration step (semi-implicit Euler on heading rate, then heading, then position).
  double step_s = 0.01;  // (0, 0.01]: 100 Hz or finer
  // Throws wf::InputError naming the field, e.g. `fajen_warren.k_g = -1: must be > 0`.
  void Validate() const;
};

struct Obstacle {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;  // >= 0; 0 = a point
};

struct WalkerState {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;       // (-pi, pi]
  double heading_rate_rad_s = 0.0;
  double speed_mps = 0.0;  // speed of the last step
};

// Wraps an angle to (-pi, pi]: belt_model's, the one definition for the belt, the walker and the stack.
using belt_model::WrapAngle;

namespace internal {
// out[i] = atan2(y[i], x[i]) and out[i] = exp(x[i]) for i < n, two at a time with glibc's vector
// math library on x86-64 (within 4 ulp of std::atan2 / std::exp; the test checks 1e-15), else the
// scalar functions. Exposed for the test.
void Atan2Pairs(const double* y, const double* x, double* out, int n);
void ExpPairs(const double* x, double* out, int n);
}  // namespace internal

class FajenWarrenModel {
 public:
  // Throws wf::InputError for invalid options.
  explicit FajenWarrenModel(const FajenWarrenOptions& options = {});

  const FajenWarrenOptions& options() const { return options_; }

  // theta'' of the equation above for `state` (rad/s^2).
  double HeadingAcceleration(const WalkerState& state, const Eigen::Vector2d& goal_m,
                             std::span<const Obstacle> obstacles) const;
  // The goal term's stiffness at goal distance `d_g`: k_g (exp(-c1 d_g) + c2).
  double GoalStiffness(double goal_distance_m) const;
  // Walking speed at goal distance `d_g` (0 inside the goal tolerance).
  double SpeedAt(double goal_distance_m) const;

  // Advances `state` by one step of `options().step_s`. With `stop` the walker stands still (its
  // heading keeps turning toward the goal, as a person turns in place). Returns true when the walker
  // is within the goal tolerance.
  bool Step(WalkerState& state, const Eigen::Vector2d& goal_m, std::span<const Obstacle> obstacles,
            bool stop = false) const;
  // The same with the walking speed scaled by `speed_scale` (clamped to [0, 1]): a person who
  // slows down (near a door, on a caution cue) but steers by the same dynamics.
  bool Step(WalkerState& state, const Eigen::Vector2d& goal_m, std::span<const Obstacle> obstacles,
            bool stop, double speed_scale) const;

 private:
  double Acceleration(const WalkerState& state, const Eigen::Vector2d& to_goal, double d_g,
                      std::span<const Obstacle> obstacles) const;

  FajenWarrenOptions options_;
};

struct PredictionOptions {
  double max_duration_s = 30.0;  // (0, 600]: give up after this much simulated time
  double max_length_m = 50.0;    // > 0: give up after walking this far
  double body_radius_m = 0.25;   // >= 0: walker radius for the collision check
  double cue_look_ahead_m = 1.0; // > 0: the cue points at the predicted path this far along it
  int sample_every_steps = 10;   // [1, 1000]: path point spacing in model steps
  void Validate() const;
};

struct PathPrediction {
  enum class Status { kReachedGoal, kCollided, kGaveUp };
  Status status = Status::kGaveUp;
  std::vector<Eigen::Vector2d> path_m;  // starts at the start position; ends where it stopped
  double duration_s = 0.0;
  double length_m = 0.0;
  double min_clearance_m = 0.0;  // smallest edge-to-edge gap between body and an obstacle (inf if none)
  // World heading (rad) from the start position to the point `cue_look_ahead_m` along the predicted
  // path (or its end when shorter): where the belt should point the walker next.
  double cue_heading_rad = 0.0;
};

// Simulates the model forward from `start` to `goal_m` among `obstacles` (known now, static).
// Throws wf::InputError for invalid prediction options.
PathPrediction PredictPath(const FajenWarrenModel& model, const WalkerState& start,
                           const Eigen::Vector2d& goal_m, std::span<const Obstacle> obstacles,
                           const PredictionOptions& options = {});

}  // namespace navstack
