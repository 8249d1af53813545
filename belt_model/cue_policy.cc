#include "belt_model/cue_policy.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "belt_model/belt_geometry.h"
#include "common/error.h"

namespace belt_model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void Require(bool ok, const char* field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << "cue_policy." << field << " = " << value << ": must be " << expected;
  throw wf::InputError(msg.str());
}

BeltCommand AllMotors(int n, BeltCommand::Kind kind, double intensity, Pulse pulse) {
  BeltCommand c;
  c.kind = kind;
  c.motors.assign(n, MotorState{intensity, pulse});
  return c;
}

double CueIntensity(const CuePolicyOptions& o, double abs_error_rad, double confidence) {
  double v = o.intensity;
  if (o.proportional_intensity) {
    v = o.intensity * std::min(1.0, abs_error_rad / (o.full_intensity_error_deg * kDeg));
  }
  if (o.scale_by_confidence) v *= confidence;
  return std::clamp(v, o.min_intensity, o.intensity);
}

// Encoding with the boundaries shifted by `hyst` toward keeping `previous`.
BeltCommand Encode(const BeltGeometry& g, const CuePolicyOptions& o, const CueRequest& r,
                   const BeltCommand* previous) {
  const int n = g.motor_count();
  if (r.stop) return AllMotors(n, BeltCommand::Kind::kStop, o.pattern_intensity, Pulse::kDoubleTap);
  const double err = WrapAngle(r.heading_error_rad);
  const double abs_err = std::abs(err);
  const double h = previous ? o.hysteresis_deg * kDeg : 0.0;
  using Kind = BeltCommand::Kind;
  const Kind was = previous ? previous->kind : Kind::kOff;
  if (r.confidence < o.min_confidence) return AllMotors(n, Kind::kOff, 0.0, Pulse::kSteady);
  const double deadband = o.deadband_deg * kDeg + (was == Kind::kOff ? h : 0.0);
  if (abs_err <= deadband) return AllMotors(n, Kind::kOff, 0.0, Pulse::kSteady);
  const double turn = o.turn_around_deg * kDeg - (was == Kind::kTurnAround ? h : 0.0);
  if (abs_err >= turn) {
    BeltCommand c = AllMotors(n, Kind::kTurnAround, 0.0, Pulse::kFast);
    const bool left = err >= 0 || abs_err >= std::numbers::pi - 1e-12;
    for (int i = 0; i < n; ++i) {
      const double a = g.motor_angle_rad(i);
      if ((left && a > 0) || (!left && a < 0)) c.motors[i].intensity = o.pattern_intensity;
    }
    return c;
  }
  BeltCommand c = AllMotors(n, Kind::kCue, 0.0, r.caution ? o.caution_pulse : o.cue_pulse);
  const double v = CueIntensity(o, abs_err, r.confidence);
  if (o.encoding == CueEncoding::kNearestMotor) {
    int m = g.NearestMotor(err);
    if (previous && was == Kind::kCue) {
      // Keep the motor that is on unless the new one is closer by more than the hysteresis.
      int on = -1;
      for (int i = 0; i < n; ++i) {
        if (previous->motors[i].intensity > 0) on = i;
      }
      // Past the midpoint between them by h means closer to the new motor by 2h.
      if (on >= 0 && on != m &&
          std::abs(WrapAngle(err - g.motor_angle_rad(on))) <
              std::abs(WrapAngle(err - g.motor_angle_rad(m))) + 2.0 * h) {
        m = on;
      }
    }
    c.motors[m].intensity = v;
  } else {
    const MotorPair p = g.Bracket(err);
    if (p.low == p.high) {
      c.motors[p.low].intensity = v;
    } else {
      // Energy-preserving split would be sqrt weights; linear weights are what funnelling studies
      // use for the perceived centre, so the perceived angle is the intensity-weighted angle.
      c.motors[p.low].intensity = v * (1.0 - p.weight_high);
      c.motors[p.high].intensity = v * p.weight_high;
    }
  }
  return c;
}

bool Differs(const BeltCommand& a, const BeltCommand& b, double intensity_step) {
  if (a.kind != b.kind || a.motors.size() != b.motors.size()) return true;
  for (size_t i = 0; i < a.motors.size(); ++i) {
    if (a.motors[i].pulse != b.motors[i].pulse) return true;
    const double x = a.motors[i].intensity, y = b.motors[i].intensity;
    if ((x > 0) != (y > 0)) return true;  // a motor turning on or off is always a change
    if (std::abs(x - y) >= std::max(intensity_step, 1e-12)) return true;
  }
  return false;
}

}  // namespace

void CuePolicyOptions::Validate() const {
  Require(intensity > 0 && intensity <= 1, "intensity", intensity, "in (0, 1]");
  Require(full_intensity_error_deg > 0 && full_intensity_error_deg <= 180,
          "full_intensity_error_deg", full_intensity_error_deg, "in (0, 180]");
  Require(min_intensity > 0 && min_intensity <= intensity, "min_intensity", min_intensity,
          "in (0, intensity]");
  Require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", min_confidence,
          "in [0, 1]");
  Require(deadband_deg >= 0 && deadband_deg < 90, "deadband_deg", deadband_deg, "in [0, 90)");
  Require(turn_around_deg > deadband_deg && turn_around_deg <= 180, "turn_around_deg",
          turn_around_deg, "in (deadband_deg, 180]");
  Require(pattern_intensity > 0 && pattern_intensity <= 1, "pattern_intensity", pattern_intensity,
          "in (0, 1]");
  Require(min_on_time_s >= 0 && min_on_time_s <= 10, "min_on_time_s", min_on_time_s, "in [0, 10]");
  Require(update_rate_hz > 0 && update_rate_hz <= 1000, "update_rate_hz", update_rate_hz,
          "in (0, 1000]");
  Require(hysteresis_deg >= 0 && hysteresis_deg <= 45, "hysteresis_deg", hysteresis_deg,
          "in [0, 45]");
  Require(smoothing_s >= 0 && smoothing_s <= 5, "smoothing_s", smoothing_s, "in [0, 5]");
  Require(intensity_step >= 0 && intensity_step <= 1, "intensity_step", intensity_step,
          "in [0, 1]");
  Require(heartbeat_s > 0 && heartbeat_s <= 0.5, "heartbeat_s", heartbeat_s, "in (0, 0.5]");
}

BeltCommand EncodeCue(const BeltGeometry& geometry, const CuePolicyOptions& options,
                      const CueRequest& request) {
  options.Validate();
  Require(request.confidence >= 0 && request.confidence <= 1, "request.confidence",
          request.confidence, "in [0, 1]");
  return Encode(geometry, options, request, nullptr);
}

CuePolicy::CuePolicy(const BeltGeometry& geometry, const CuePolicyOptions& options)
    : geometry_(geometry), options_(options) {
  options_.Validate();
  current_ = AllMotors(geometry_.motor_count(), BeltCommand::Kind::kOff, 0.0, Pulse::kSteady);
}

std::optional<BeltCommand> CuePolicy::Update(const CueRequest& request,
                                             std::chrono::nanoseconds now) {
  Require(request.confidence >= 0 && request.confidence <= 1, "request.confidence",
          request.confidence, "in [0, 1]");
  WF_DEMAND(!last_update_ || now >= *last_update_);
  // Exponential low-pass of the error along the circle, with the factor for the elapsed time.
  if (!last_update_ || options_.smoothing_s <= 0) {
    smoothed_error_rad_ = WrapAngle(request.heading_error_rad);
  } else {
    const double dt = std::chrono::duration<double>(now - *last_update_).count();
    const double alpha = 1.0 - std::exp(-dt / options_.smoothing_s);
    smoothed_error_rad_ =
        WrapAngle(smoothed_error_rad_ + alpha * WrapAngle(request.heading_error_rad - smoothed_error_rad_));
  }
  last_update_ = now;
  CueRequest smoothed = request;
  smoothed.heading_error_rad = smoothed_error_rad_;
  BeltCommand next = Encode(geometry_, options_, smoothed, last_change_ ? &current_ : nullptr);
  if (last_change_ && !Differs(next, current_, options_.intensity_step)) return std::nullopt;
  const bool urgent = next.kind == BeltCommand::Kind::kStop;
  if (last_change_ && !urgent) {
    const double hold_s = std::max(options_.min_on_time_s, 1.0 / options_.update_rate_hz);
    if (std::chrono::duration<double>(now - *last_change_).count() < hold_s) return std::nullopt;
  }
  current_ = std::move(next);
  last_change_ = now;
  ++changes_;
  return current_;
}

void CuePolicy::Drive(Belt& belt, const CueRequest& request, std::chrono::nanoseconds now) {
  if (std::optional<BeltCommand> c = Update(request, now)) {
    belt.Send(*c, now);
    last_message_ = now;
  } else if (!last_message_ ||
             std::chrono::duration<double>(now - *last_message_).count() >= options_.heartbeat_s) {
    belt.Heartbeat(now);
    last_message_ = now;
  }
}

}  // namespace belt_model
