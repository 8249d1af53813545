#include "belt_model/cue_perception.h"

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
  msg << "user." << field << " = " << value << ": must be " << expected;
  throw wf::InputError(msg.str());
}

double Seconds(std::chrono::nanoseconds t) { return std::chrono::duration<double>(t).count(); }

}  // namespace

void UserProfile::Validate() const {
  Require(single_motor_sigma_deg >= 0 && single_motor_sigma_deg <= 90, "single_motor_sigma_deg",
          single_motor_sigma_deg, "in [0, 90]");
  Require(funnelled_sigma_deg >= 0 && funnelled_sigma_deg <= 90, "funnelled_sigma_deg",
          funnelled_sigma_deg, "in [0, 90]");
  Require(reaction_latency_s >= 0.05 && reaction_latency_s <= 2, "reaction_latency_s",
          reaction_latency_s, "in [0.05, 2]");
  Require(latency_jitter_s >= 0 && latency_jitter_s <= 0.5, "latency_jitter_s", latency_jitter_s,
          "in [0, 0.5]");
  Require(short_cue_s >= 0 && short_cue_s <= 2, "short_cue_s", short_cue_s, "in [0, 2]");
  Require(miss_probability >= 0 && miss_probability <= 1, "miss_probability", miss_probability,
          "in [0, 1]");
  Require(look_ahead_m > 0 && look_ahead_m <= 20, "look_ahead_m", look_ahead_m, "in (0, 20]");
  Require(walking_speed_mps > 0 && walking_speed_mps <= 3, "walking_speed_mps", walking_speed_mps,
          "in (0, 3]");
  Require(turn_in_place_deg > 0 && turn_in_place_deg <= 180, "turn_in_place_deg",
          turn_in_place_deg, "in (0, 180]");
  Require(turn_done_deg > 0 && turn_done_deg <= turn_in_place_deg, "turn_done_deg", turn_done_deg,
          "in (0, turn_in_place_deg]");
  Require(standing_turn_deg >= turn_done_deg && standing_turn_deg <= 180, "standing_turn_deg",
          standing_turn_deg, "in [turn_done_deg, 180]");
  Require(turn_on_spot_deg_s > 0 && turn_on_spot_deg_s <= 720, "turn_on_spot_deg_s", turn_on_spot_deg_s,
          "in (0, 720]");
  Require(caution_speed_factor > 0 && caution_speed_factor <= 1, "caution_speed_factor",
          caution_speed_factor, "in (0, 1]");
  Require(cane_length_m > 0 && cane_length_m <= 3, "cane_length_m", cane_length_m, "in (0, 3]");
  Require(cane_half_angle_deg > 0 && cane_half_angle_deg <= 90, "cane_half_angle_deg",
          cane_half_angle_deg, "in (0, 90]");
  Require(cane_rays >= 1 && cane_rays <= 64, "cane_rays", cane_rays, "in [1, 64]");
  Require(cane_memory_s >= 0 && cane_memory_s <= 60, "cane_memory_s", cane_memory_s, "in [0, 60]");
}

UserProfile DrawUserProfile(std::mt19937& rng) {
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  UserProfile p;
  p.reaction_latency_s = u(0.2, 0.7);
  p.single_motor_sigma_deg = u(7.0, 14.0);
  p.funnelled_sigma_deg = 1.5 * p.single_motor_sigma_deg;
  p.walking_speed_mps = u(1.0, 1.4);
  p.miss_probability = u(0.0, 0.2);
  return p;
}

CuePerception::CuePerception(const BeltGeometry& geometry, const UserProfile& profile,
                             std::uint32_t seed)
    : geometry_(geometry), profile_(profile), rng_(seed), walking_(profile.starts_walking) {
  profile_.Validate();
}

PerceivedCue CuePerception::Decode(const BeltCommand& command) {
  using Kind = BeltCommand::Kind;
  PerceivedCue out;
  if (command.kind == Kind::kStop) {
    out.kind = PerceivedCue::Kind::kStop;
    return out;
  }
  if (command.kind == Kind::kOff) return out;
  // Active motors: their count and intensity-weighted angle.
  double weight = 0.0, weighted_angle = 0.0;
  int active = 0, last = 0;
  bool caution = false;
  const int n = std::min<int>(geometry_.motor_count(), static_cast<int>(command.motors.size()));
  for (int i = 0; i < n; ++i) {
    const double v = command.motors[i].intensity;
    if (v <= 0) continue;
    ++active;
    last = i;
    caution = caution || command.motors[i].pulse == profile_.caution_pulse;
    weight += v;
    weighted_angle += v * geometry_.motor_angle_rad(i);
  }
  if (active == 0) return out;
  const double centre = weighted_angle / weight;
  if (command.kind == Kind::kTurnAround) {
    out.kind = PerceivedCue::Kind::kTurnAround;
    out.angle_rad = (centre >= 0 ? 1.0 : -1.0) * (std::numbers::pi - 0.01);
    return out;
  }
  const double sigma =
      (active == 1 ? profile_.single_motor_sigma_deg : profile_.funnelled_sigma_deg) * kDeg;
  const double noise = sigma > 0 ? std::normal_distribution<double>(0.0, sigma)(rng_) : 0.0;
  out.kind = PerceivedCue::Kind::kDirection;
  out.caution = caution;
  out.angle_rad = WrapAngle((active == 1 ? geometry_.motor_angle_rad(last) : centre) + noise);
  return out;
}

void CuePerception::Feel(const BeltCommand& command, std::chrono::nanoseconds now,
                         std::optional<double> body_heading_rad) {
  WF_DEMAND(pending_.empty() || now >= pending_.back().felt);
  if (!pending_.empty() && Seconds(now - pending_.back().felt) < profile_.short_cue_s &&
      profile_.miss_probability > 0 &&
      std::bernoulli_distribution(profile_.miss_probability)(rng_)) {
    pending_.pop_back();
    ++missed_;
  }
  double latency_s = profile_.reaction_latency_s;
  if (profile_.latency_jitter_s > 0) {
    latency_s += std::normal_distribution<double>(0.0, profile_.latency_jitter_s)(rng_);
  }
  latency_s = std::max(0.05, latency_s);
  const auto act_at = now + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::duration<double>(latency_s));
  // Cues are acted on in the order felt; a later cue never overtakes an earlier one.
  pending_.push_back({command, now,
                      std::max(act_at, pending_.empty() ? act_at : pending_.back().act_at),
                      body_heading_rad});
}

void CuePerception::Update(std::chrono::nanoseconds now, const Eigen::Vector2d& /*position_m*/,
                           double heading_rad) {
  if (!initialised_) {
    believed_heading_rad_ = WrapAngle(heading_rad);
    initialised_ = true;
  }
  while (!pending_.empty() && pending_.front().act_at <= now) {
    const Pending p = std::move(pending_.front());
    pending_.pop_front();
    latencies_s_.push_back(Seconds(p.act_at - p.felt));
    const PerceivedCue cue = Decode(p.command);
    const double reference_rad = p.heading_rad ? *p.heading_rad : heading_rad;
    switch (cue.kind) {
      case PerceivedCue::Kind::kStop:
        walking_ = false;
        turning_around_ = false;
        cautious_ = false;
        break;
      case PerceivedCue::Kind::kSilent:
        // "On course": keep going the way the body faces (a stopped person stays stopped).
        believed_heading_rad_ = WrapAngle(heading_rad);
        turning_around_ = false;
        break;
      case PerceivedCue::Kind::kDirection:
      {
        // Turning on the spot counts as standing.
        const bool standing = !walking_ || turning_around_;
        const double turn_deg = standing ? profile_.standing_turn_deg : profile_.turn_in_place_deg;
        walking_ = true;
        cautious_ = cue.caution;
        turning_around_ = std::abs(cue.angle_rad) > turn_deg * kDeg;
        believed_heading_rad_ = WrapAngle(reference_rad + cue.angle_rad);
        break;
      }
      case PerceivedCue::Kind::kTurnAround:
        walking_ = true;
        cautious_ = false;
        turning_around_ = true;
        believed_heading_rad_ = WrapAngle(reference_rad + cue.angle_rad);
        break;
    }
  }
}

bool CuePerception::turn_in_place(double heading_rad) {
  if (turning_around_ &&
      std::abs(WrapAngle(believed_heading_rad_ - heading_rad)) <= profile_.turn_done_deg * kDeg) {
    turning_around_ = false;
  }
  return turning_around_;
}

Eigen::Vector2d CuePerception::BelievedGoal(const Eigen::Vector2d& position_m) const {
  return position_m + profile_.look_ahead_m * Eigen::Vector2d(std::cos(believed_heading_rad_),
                                                              std::sin(believed_heading_rad_));
}

std::vector<double> CuePerception::CaneRayAngles() const {
  std::vector<double> out;
  const int n = profile_.cane_rays;
  const double half = profile_.cane_half_angle_deg * kDeg;
  for (int i = 0; i < n; ++i) out.push_back(n == 1 ? 0.0 : -half + 2.0 * half * i / (n - 1));
  return out;
}

void CuePerception::CaneTouches(std::span<const Eigen::Vector2d> points_m,
                                std::chrono::nanoseconds now) {
  if (!profile_.cane) return;
  // Forget old touches; merge a new touch with one within 10 cm (the same spot, felt again).
  std::erase_if(touches_, [&](const Touch& t) {
    return Seconds(now - t.time) > profile_.cane_memory_s;
  });
  for (const Eigen::Vector2d& p : points_m) {
    auto same = std::find_if(touches_.begin(), touches_.end(), [&](const Touch& t) {
      return (t.position_m - p).squaredNorm() < 0.01;
    });
    if (same != touches_.end()) {
      same->time = now;
    } else {
      touches_.push_back({p, now});
    }
  }
}

std::vector<Eigen::Vector2d> CuePerception::RememberedObstacles(std::chrono::nanoseconds now) const {
  std::vector<Eigen::Vector2d> out;
  for (const Touch& t : touches_) {
    if (Seconds(now - t.time) <= profile_.cane_memory_s) out.push_back(t.position_m);
  }
  return out;
}

}  // namespace belt_model
