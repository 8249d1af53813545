#include "belt_model/cue_policy.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "belt_model/recording_belt.h"
#include "common/error.h"

namespace belt_model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Kind = BeltCommand::Kind;
using std::chrono::milliseconds;

std::vector<double> Intensities(const BeltCommand& c) {
  std::vector<double> v;
  for (const MotorState& m : c.motors) v.push_back(m.intensity);
  return v;
}

CueRequest Error(double deg, double confidence = 1.0) {
  CueRequest r;
  r.heading_error_rad = deg * kDeg;
  r.confidence = confidence;
  return r;
}

TEST(EncodeCue, NearestMotorLightsOneMotorAtFullIntensity) {
  BeltGeometry g;
  CuePolicyOptions o;
  const BeltCommand c = EncodeCue(g, o, Error(40));
  EXPECT_EQ(c.kind, Kind::kCue);
  EXPECT_EQ(Intensities(c), (std::vector<double>{0, 0, 0, 0, 1, 0}));
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(-20))), (std::vector<double>{0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(-100))), (std::vector<double>{1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(c.motors[4].pulse, Pulse::kSteady);
}

TEST(EncodeCue, FunnellingSharesTheCueBetweenNeighboursByAngle) {
  BeltGeometry g;
  CuePolicyOptions o;
  o.encoding = CueEncoding::kFunnelled;
  const BeltCommand c = EncodeCue(g, o, Error(25));  // between 15 (motor 3) and 45 (motor 4)
  const std::vector<double> v = Intensities(c);
  EXPECT_NEAR(v[3], 2.0 / 3.0, 1e-9);
  EXPECT_NEAR(v[4], 1.0 / 3.0, 1e-9);
  EXPECT_EQ(v[0] + v[1] + v[2] + v[5], 0.0);
  // On a motor's own angle only that motor is on; beyond the last motor the edge motor alone.
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(45))), (std::vector<double>{0, 0, 0, 0, 1, 0}));
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(-90))), (std::vector<double>{1, 0, 0, 0, 0, 0}));
}

TEST(EncodeCue, ProportionalIntensityGrowsWithErrorAndConfidenceScales) {
  BeltGeometry g;
  CuePolicyOptions o;
  o.proportional_intensity = true;
  o.full_intensity_error_deg = 80;
  EXPECT_NEAR(EncodeCue(g, o, Error(40)).motors[4].intensity, 0.5, 1e-9);
  EXPECT_NEAR(EncodeCue(g, o, Error(-60)).motors[0].intensity, 0.75, 1e-9);
  EXPECT_NEAR(EncodeCue(g, o, Error(-100)).motors[0].intensity, 1.0, 1e-9);
  EXPECT_NEAR(EncodeCue(g, o, Error(12)).motors[3].intensity, 0.3, 1e-9);  // floor
  o.proportional_intensity = false;
  o.scale_by_confidence = true;
  EXPECT_NEAR(EncodeCue(g, o, Error(40, 0.6)).motors[4].intensity, 0.6, 1e-9);
  o.min_confidence = 0.5;
  EXPECT_EQ(EncodeCue(g, o, Error(40, 0.4)).kind, Kind::kOff);
  EXPECT_THROW(EncodeCue(g, o, Error(40, 1.5)), wf::InputError);
}

TEST(EncodeCue, DeadbandAroundStraightAheadIsSilent) {
  BeltGeometry g;
  CuePolicyOptions o;
  o.deadband_deg = 8;
  EXPECT_EQ(EncodeCue(g, o, Error(0)).kind, Kind::kOff);
  EXPECT_EQ(EncodeCue(g, o, Error(7.9)).kind, Kind::kOff);
  EXPECT_EQ(EncodeCue(g, o, Error(-7.9)).kind, Kind::kOff);
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(0))), std::vector<double>(6, 0.0));
  EXPECT_EQ(EncodeCue(g, o, Error(8.1)).kind, Kind::kCue);
  EXPECT_EQ(EncodeCue(g, o, Error(-8.1)).motors[2].intensity, 1.0);
}

TEST(EncodeCue, StopAndTurnAroundPatternsAreDistinct) {
  BeltGeometry g;
  CuePolicyOptions o;
  CueRequest stop = Error(30);
  stop.stop = true;
  const BeltCommand s = EncodeCue(g, o, stop);
  EXPECT_EQ(s.kind, Kind::kStop);
  for (const MotorState& m : s.motors) EXPECT_EQ(m, (MotorState{1.0, Pulse::kDoubleTap}));

  const BeltCommand left = EncodeCue(g, o, Error(150));
  EXPECT_EQ(left.kind, Kind::kTurnAround);
  EXPECT_EQ(Intensities(left), (std::vector<double>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(left.motors[5].pulse, Pulse::kFast);
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(-120))), (std::vector<double>{1, 1, 1, 0, 0, 0}));
  EXPECT_EQ(Intensities(EncodeCue(g, o, Error(180))), (std::vector<double>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(EncodeCue(g, o, Error(100)).kind, Kind::kCue);  // below turn_around_deg = 110
}

TEST(CuePolicyOptions, ValidateNamesTheField) {
  CuePolicyOptions o;
  o.deadband_deg = 95;
  try {
    o.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "cue_policy.deadband_deg = 95: must be in [0, 90)");
  }
  o = {};
  o.turn_around_deg = 5;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.update_rate_hz = 0;
  EXPECT_THROW(CuePolicy(BeltGeometry(), o), wf::InputError);
}

// Drives a policy for 60 s at 30 Hz with the heading error at a motor boundary plus noise, and
// counts the commands that reach the belt.
long CountChanges(const CuePolicyOptions& o, double mean_deg, double sigma_deg, uint32_t seed) {
  BeltGeometry g;
  CuePolicy policy(g, o);
  RecordingBelt belt;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_deg);
  for (int i = 0; i < 60 * 30; ++i) {
    policy.Drive(belt, Error(mean_deg + noise(rng)), milliseconds(i * 1000 / 30));
  }
  EXPECT_EQ(belt.changes(), policy.changes());
  return belt.changes();
}

TEST(CuePolicy, DoesNotBuzzUnderANoisyHeading) {
  CuePolicyOptions naive;
  naive.min_on_time_s = 0;
  naive.update_rate_hz = 1000;
  naive.hysteresis_deg = 0;
  naive.intensity_step = 0;
  naive.smoothing_s = 0;
  // 30 deg is the boundary between the 15 and 45 deg motors: a naive policy flips every other frame.
  const long naive_changes = CountChanges(naive, 30, 4, 1);
  EXPECT_GT(naive_changes, 500);
  CuePolicyOptions tuned;  // defaults: 0.15 s smoothing, 0.3 s on-time, 5 Hz, 5 deg hysteresis
  const long tuned_changes = CountChanges(tuned, 30, 4, 1);
  EXPECT_LT(tuned_changes, 40) << "over 60 s";
  // The rate limit alone caps changes at 60 s / 0.3 s.
  tuned.hysteresis_deg = 0;
  tuned.smoothing_s = 0;
  EXPECT_LE(CountChanges(tuned, 30, 4, 1), 201);
  // Funnelled and proportional cues vary continuously; the intensity step keeps them quiet too.
  CuePolicyOptions funnel;
  funnel.encoding = CueEncoding::kFunnelled;
  funnel.proportional_intensity = true;
  EXPECT_LT(CountChanges(funnel, 30, 4, 2), 80);
  // The deadband boundary is guarded by the hysteresis as well.
  EXPECT_LT(CountChanges(CuePolicyOptions{}, 10, 3, 3), 40);
}

TEST(CuePolicy, HoldsACueForTheMinimumOnTimeButStopsAtOnce) {
  BeltGeometry g;
  CuePolicyOptions o;
  o.min_on_time_s = 0.5;
  o.smoothing_s = 0;
  CuePolicy policy(g, o);
  ASSERT_TRUE(policy.Update(Error(40), milliseconds(0)));
  EXPECT_FALSE(policy.Update(Error(-40), milliseconds(200)));  // held
  EXPECT_EQ(policy.current().motors[4].intensity, 1.0);
  const auto turned = policy.Update(Error(-40), milliseconds(500));
  ASSERT_TRUE(turned);
  EXPECT_EQ(turned->motors[1].intensity, 1.0);
  CueRequest stop = Error(0);
  stop.stop = true;
  const auto stopped = policy.Update(stop, milliseconds(510));  // a stop does not wait
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->kind, Kind::kStop);
  EXPECT_FALSE(policy.Update(stop, milliseconds(600)));  // unchanged: nothing to send
}

TEST(CuePolicy, DriveSendsHeartbeatsWhileNothingChanges) {
  BeltGeometry g;
  CuePolicy policy(g, CuePolicyOptions{});
  RecordingBelt belt;
  for (int ms = 0; ms <= 1000; ms += 50) policy.Drive(belt, Error(40), milliseconds(ms));
  EXPECT_EQ(belt.commands().size(), 1u);
  // One message at least every 150 ms.
  EXPECT_GE(belt.heartbeats().size(), 6u);
  EXPECT_LE(belt.heartbeats().size(), 7u);
}

}  // namespace
}  // namespace belt_model
