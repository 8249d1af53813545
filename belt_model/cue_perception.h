// How a person decodes the belt: the human side of the loop, for the simulated walker.
//
// A user profile (drawn from a seeded generator or given) sets how well the person localises a motor,
// how late they react and how often they miss a short cue. The person's decision is a believed walking
// direction in the world: heading at reaction time + perceived cue angle. The walker steers toward a
// point `look_ahead_m` ahead in that direction (`BelievedGoal`), which moves with the walker, so the
// direction persists until the next cue. Patterns:
//  - kCue: one active motor is felt at its angle + N(0, single_motor_sigma); two or more active
//    motors (funnelling) at their intensity-weighted mean angle + N(0, funnelled_sigma);
//  - kOff ("on course"): keep walking straight ahead;
//  - kStop: stop until the next kCue or kTurnAround;
//  - kTurnAround: turn toward the side of the active motors until facing backwards.
// For a turn-around, for any cue felt beyond `turn_in_place_deg`, and for a cue beyond
// `standing_turn_deg` felt while standing, `turn_in_place()` tells the locomotion to turn without
// walking until the body is within `turn_done_deg` of the new direction.
// Each cue is acted on after its own reaction latency, N(reaction_latency, latency_jitter) clamped to
// >= 0.05 s. A cue replaced by another within `short_cue_s` of its onset is missed with probability
// `miss_probability` (drawn when the replacement arrives, if not yet acted on).
//
// The optional cane: the simulator reports the points the cane touches within `cane_length_m` ahead
// (over +/- cane_half_angle_deg); the person remembers them for `cane_memory_s` and steers around them
// (they become obstacle terms of the walker's locomotion).
//
// Angles: radians, body frame positive to the left (belt_geometry.h); world headings counter-clockwise
// from +x. Same seed and same inputs give the same outputs. Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "belt_model/belt.h"
#include "belt_model/belt_geometry.h"

namespace belt_model {

struct UserProfile {
  double single_motor_sigma_deg = 10.0;  // [0, 90]
  double funnelled_sigma_deg = 15.0;     // [0, 90]
  double reaction_latency_s = 0.4;       // [0.05, 2]; people range 0.2-0.7
  double latency_jitter_s = 0.05;        // [0, 0.5]
  double short_cue_s = 0.25;             // [0, 2]
  double miss_probability = 0.1;         // [0, 1]
  double look_ahead_m = 2.0;             // (0, 20]
  double walking_speed_mps = 1.2;        // (0, 3]
  bool starts_walking = true;            // walks straight ahead before the first cue
  // A cue felt further off than this makes the person turn on the spot (as people do for sharp
  // turns) until the body is within `turn_done_deg` of the believed direction.
  double turn_in_place_deg = 60.0;  // (0, 180]
  double turn_done_deg = 5.0;       // (0, turn_in_place_deg]
  // A person standing still (before the first cue, after a stop) turns on the spot toward any cue
  // felt further off than this before stepping off, instead of walking off on a curve.
  double standing_turn_deg = 20.0;  // [turn_done_deg, 180]
  // The fastest the person turns on the spot (deg/s): asked to turn around, or before a sharp
  // turn, people take about two seconds for a half turn. (0, 720]
  double turn_on_spot_deg_s = 90.0;
  // A direction cue that pulses `caution_pulse` (the policy's caution cue, cue_policy.h) makes the
  // person walk at caution_speed_factor x their speed until a direction cue with another pulse, a
  // stop or a turn-around; "on course" (kOff) keeps the pace. 1 = the person ignores caution.
  Pulse caution_pulse = Pulse::kSlow;
  double caution_speed_factor = 0.5;  // (0, 1]
  bool cane = false;
  double cane_length_m = 1.0;       // (0, 3]
  double cane_half_angle_deg = 30;  // (0, 90]
  int cane_rays = 7;                // [1, 64]: directions the simulator probes over the cane's arc
  double cane_memory_s = 3.0;       // [0, 60]
  // Throws wf::InputError naming the field, e.g. `user.reaction_latency_s = 0: must be in [0.05, 2]`.
  void Validate() const;
};

// A profile drawn from the population: latency U[0.2, 0.7] s, localisation sigma U[7, 14] deg
// (funnelled 1.5x), speed U[1.0, 1.4] m/s, miss probability U[0, 0.2]; the rest at defaults.
UserProfile DrawUserProfile(std::mt19937& rng);

struct PerceivedCue {
  enum class Kind { kSilent, kDirection, kStop, kTurnAround };
  Kind kind = Kind::kSilent;
  double angle_rad = 0.0;  // body frame; for kTurnAround +-(pi - 0.01) on the felt side
  bool caution = false;    // kDirection whose active motors pulse the profile's caution_pulse
};

class CuePerception {
 public:
  // Keeps a reference to `geometry` (must outlive this). Throws wf::InputError for a bad profile.
  CuePerception(const BeltGeometry& geometry, const UserProfile& profile, std::uint32_t seed);

  // One draw of what the person feels for `command` (advances the generator).
  PerceivedCue Decode(const BeltCommand& command);

  // The belt changes to `command` at `now` (times must not go backwards). With
  // `body_heading_rad`, the heading when the cue was felt, the person refers the cue to the body as
  // it was then (keeping track of their own turning while they react); without it, to the body at
  // reaction time.
  void Feel(const BeltCommand& command, std::chrono::nanoseconds now,
            std::optional<double> body_heading_rad = std::nullopt);
  // Acts on every cue whose reaction time has come by `now`, with the body pose at `now`.
  void Update(std::chrono::nanoseconds now, const Eigen::Vector2d& position_m, double heading_rad);

  bool walking() const { return walking_; }
  // Fraction of the walking speed the person walks at now: caution_speed_factor after a caution
  // cue, else 1.
  double speed_scale() const { return cautious_ ? profile_.caution_speed_factor : 1.0; }
  double believed_heading_rad() const { return believed_heading_rad_; }
  // True while the person turns on the spot (after a turn-around or a sharp cue) and `heading_rad`
  // is still more than turn_done_deg from the believed direction. Latches off once reached.
  bool turn_in_place(double heading_rad);
  // Where the person steers now: `look_ahead_m` ahead of `position_m` in the believed direction.
  Eigen::Vector2d BelievedGoal(const Eigen::Vector2d& position_m) const;

  // Cane. Directions (body frame) the simulator should probe; what it touched, in the world.
  std::vector<double> CaneRayAngles() const;
  void CaneTouches(std::span<const Eigen::Vector2d> points_m, std::chrono::nanoseconds now);
  std::vector<Eigen::Vector2d> RememberedObstacles(std::chrono::nanoseconds now) const;

  // Statistics for tests and reports.
  const std::vector<double>& reaction_latencies_s() const { return latencies_s_; }
  long cues_acted() const { return static_cast<long>(latencies_s_.size()); }
  long cues_missed() const { return missed_; }
  const UserProfile& profile() const { return profile_; }

 private:
  struct Pending {
    BeltCommand command;
    std::chrono::nanoseconds felt{0};
    std::chrono::nanoseconds act_at{0};
    std::optional<double> heading_rad;
  };
  struct Touch {
    Eigen::Vector2d position_m;
    std::chrono::nanoseconds time{0};
  };

  const BeltGeometry& geometry_;
  UserProfile profile_;
  std::mt19937 rng_;
  std::deque<Pending> pending_;
  std::vector<Touch> touches_;
  bool walking_;
  bool initialised_ = false;
  bool turning_around_ = false;
  bool cautious_ = false;
  double believed_heading_rad_ = 0.0;
  std::vector<double> latencies_s_;
  long missed_ = 0;
};

}  // namespace belt_model
