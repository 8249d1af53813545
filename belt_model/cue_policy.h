// Cue encoding policies: from where the walker should head (relative to the body) to motor activity.
//
// `EncodeCue` is the pure mapping; `CuePolicy` adds what keeps a real belt from buzzing: a minimum
// on-time per command, a maximum update rate, hysteresis at motor, deadband and turn-around
// boundaries, and an intensity step below which changes are not sent. All parameters live in
// `CuePolicyOptions` because closed-loop tuning sweeps them.
//
// Angles follow belt_geometry.h: radians, positive = left of straight ahead.
#pragma once

#include <chrono>
#include <optional>

#include "belt_model/belt.h"
#include "belt_model/belt_geometry.h"

namespace belt_model {

enum class CueEncoding {
  kNearestMotor,  // the one motor closest to the heading error
  kFunnelled,     // the two bracketing motors, intensity shared by angle (tactile funnelling)
};

struct CueRequest {
  double heading_error_rad = 0.0;  // desired heading minus body heading, wrapped to (-pi, pi]
  double confidence = 1.0;         // [0, 1]: how sure the stack is of the direction
  bool stop = false;               // the walker must stop (goal reached, danger ahead)
  bool caution = false;            // slow down (a door or obstacle close ahead): cues pulse
                                   // with caution_pulse instead of cue_pulse
};

struct CuePolicyOptions {
  CueEncoding encoding = CueEncoding::kNearestMotor;
  double intensity = 1.0;             // (0, 1]: intensity of a full cue
  bool proportional_intensity = false;  // intensity grows with |heading error|
  double full_intensity_error_deg = 75.0;  // (0, 180]: proportional cues reach `intensity` here
  double min_intensity = 0.3;         // (0, intensity]: floor of proportional/confidence cues
  bool scale_by_confidence = false;   // intensity multiplied by the request's confidence
  double min_confidence = 0.0;        // [0, 1]: below it the belt is silent (kOff)
  double deadband_deg = 10.0;         // [0, 90): |error| inside is "on course": belt silent (kOff)
  double turn_around_deg = 110.0;     // (deadband_deg, 180]: |error| beyond is kTurnAround
  double pattern_intensity = 1.0;     // (0, 1]: intensity of the stop and turn-around patterns
  Pulse cue_pulse = Pulse::kSteady;
  Pulse caution_pulse = Pulse::kSlow;  // pulse of cues under CueRequest::caution
  // Anti-buzz.
  double min_on_time_s = 0.3;   // [0, 10]: a command is held at least this long (a stop overrides)
  double update_rate_hz = 5.0;  // (0, 1000]: at most this many changes per second
  double hysteresis_deg = 5.0;  // [0, 45]: how far past a motor, deadband or turn-around boundary
                                // the error must go before the cue moves
  double smoothing_s = 0.15;    // [0, 5]: time constant of the low-pass on the heading error
  double intensity_step = 0.1;  // [0, 1]: smaller per-motor intensity changes are not sent
  double heartbeat_s = 0.15;    // (0, 0.5]: Drive() sends a heartbeat when nothing changed this long
  // Throws wf::InputError naming the field, e.g. `cue_policy.deadband_deg = 95: must be in [0, 90)`.
  void Validate() const;
};

// The command for `request`, without smoothing, hysteresis or timing:
//  - stop -> kStop: every motor at pattern_intensity, Pulse::kDoubleTap;
//  - confidence below min_confidence, or |error| <= deadband -> kOff (all motors 0);
//  - |error| >= turn_around -> kTurnAround: the motors on the target's side (left for exactly
//    behind) at pattern_intensity, Pulse::kFast, the others 0;
//  - otherwise kCue by the encoding, every motor listed (0 for inactive ones), pulsing cue_pulse
//    (caution_pulse when the request asks for caution).
// Throws wf::InputError for invalid options or a confidence outside [0, 1].
BeltCommand EncodeCue(const BeltGeometry& geometry, const CuePolicyOptions& options,
                      const CueRequest& request);

// Stateful policy for one belt. Not thread-safe.
class CuePolicy {
 public:
  // Keeps a reference to `geometry`, which must outlive the policy. Throws wf::InputError.
  CuePolicy(const BeltGeometry& geometry, const CuePolicyOptions& options);

  // The command to send at `now` if the belt should change, or nullopt to keep the current one.
  // The heading error is low-passed first (a stop request is not). `now` must not go backwards.
  std::optional<BeltCommand> Update(const CueRequest& request, std::chrono::nanoseconds now);
  // Update(), then Send() the change to `belt`, or Heartbeat() when the last message is older than
  // heartbeat_s.
  void Drive(Belt& belt, const CueRequest& request, std::chrono::nanoseconds now);

  const BeltCommand& current() const { return current_; }
  const CuePolicyOptions& options() const { return options_; }
  long changes() const { return changes_; }

 private:
  const BeltGeometry& geometry_;
  CuePolicyOptions options_;
  BeltCommand current_;
  std::optional<std::chrono::nanoseconds> last_change_;
  std::optional<std::chrono::nanoseconds> last_message_;
  std::optional<std::chrono::nanoseconds> last_update_;
  double smoothed_error_rad_ = 0.0;
  long changes_ = 0;
};

}  // namespace belt_model
