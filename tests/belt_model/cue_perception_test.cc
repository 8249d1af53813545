#include "belt_model/cue_perception.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "belt_model/cue_policy.h"
#include "common/error.h"

namespace belt_model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using std::chrono::milliseconds;

struct Stats {
  double mean = 0.0;
  double sd = 0.0;
};
Stats Of(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / (v.size() - 1));
  return s;
}

BeltCommand Cue(std::vector<double> intensities) {
  BeltCommand c;
  c.kind = BeltCommand::Kind::kCue;
  for (double v : intensities) c.motors.push_back({v, Pulse::kSteady});
  return c;
}

CueRequest Error(double deg) {
  CueRequest r;
  r.heading_error_rad = deg * kDeg;
  return r;
}

TEST(CuePerception, SingleMotorIsFeltAtItsAngleWithTheConfiguredError) {
  BeltGeometry g;
  CuePerception person(g, UserProfile{}, 11);
  std::vector<double> deg;
  for (int i = 0; i < 20000; ++i) {
    const PerceivedCue p = person.Decode(Cue({0, 0, 0, 0, 1, 0}));
    ASSERT_EQ(p.kind, PerceivedCue::Kind::kDirection);
    deg.push_back(p.angle_rad / kDeg);
  }
  const Stats s = Of(deg);
  EXPECT_NEAR(s.mean, 45.0, 0.3);
  EXPECT_NEAR(s.sd, 10.0, 0.3);
}

TEST(CuePerception, FunnelledPairIsFeltAtTheWeightedAngleWithLargerError) {
  BeltGeometry g;
  UserProfile profile;
  profile.funnelled_sigma_deg = 16;
  CuePerception person(g, profile, 12);
  std::vector<double> deg;
  for (int i = 0; i < 20000; ++i) {
    deg.push_back(person.Decode(Cue({0, 0, 0, 2.0 / 3.0, 1.0 / 3.0, 0})).angle_rad / kDeg);
  }
  const Stats s = Of(deg);
  EXPECT_NEAR(s.mean, 25.0, 0.4);
  EXPECT_NEAR(s.sd, 16.0, 0.4);
}

TEST(CuePerception, ReactionLatencyMatchesTheProfile) {
  BeltGeometry g;
  UserProfile profile;
  profile.reaction_latency_s = 0.55;
  profile.latency_jitter_s = 0.06;
  CuePerception person(g, profile, 13);
  for (int k = 0; k < 3000; ++k) {
    person.Feel(Cue({0, 0, 0, 0, k % 2 ? 1.0 : 0.0, k % 2 ? 0.0 : 1.0}), milliseconds(k * 1000));
    for (int ms = 1; ms <= 1000; ms += 1) person.Update(milliseconds(k * 1000 + ms), {0, 0}, 0.0);
  }
  ASSERT_EQ(person.cues_acted(), 3000);
  const Stats s = Of(person.reaction_latencies_s());
  EXPECT_NEAR(s.mean, 0.55, 0.005);
  EXPECT_NEAR(s.sd, 0.06, 0.005);
}

TEST(CuePerception, ActsOnACueOnlyAfterTheLatency) {
  BeltGeometry g;
  UserProfile profile;
  profile.latency_jitter_s = 0;
  profile.single_motor_sigma_deg = 0;
  CuePerception person(g, profile, 1);
  person.Update(milliseconds(0), {0, 0}, 0.2);
  EXPECT_NEAR(person.believed_heading_rad(), 0.2, 1e-12);  // walking straight on at first
  person.Feel(Cue({0, 0, 0, 0, 1, 0}), milliseconds(0));
  person.Update(milliseconds(399), {0, 0}, 0.2);
  EXPECT_NEAR(person.believed_heading_rad(), 0.2, 1e-12);
  person.Update(milliseconds(401), {1, 0}, 0.1);
  // Heading at reaction time + the motor's angle, 2 m ahead.
  EXPECT_NEAR(person.believed_heading_rad(), 0.1 + 45 * kDeg, 1e-12);
  const Eigen::Vector2d goal = person.BelievedGoal({1, 0});
  EXPECT_NEAR((goal - Eigen::Vector2d(1, 0)).norm(), 2.0, 1e-12);
  EXPECT_NEAR(std::atan2(goal.y(), goal.x() - 1), 0.1 + 45 * kDeg, 1e-12);
}

TEST(CuePerception, MissesShortCuesWithTheConfiguredProbability) {
  BeltGeometry g;
  UserProfile profile;
  profile.miss_probability = 0.3;
  CuePerception person(g, profile, 14);
  const int pairs = 4000;
  for (int k = 0; k < pairs; ++k) {
    // A 100 ms cue, then a long one: only the short one may be missed.
    person.Feel(Cue({1, 0, 0, 0, 0, 0}), milliseconds(k * 2000));
    person.Feel(Cue({0, 0, 0, 0, 0, 1}), milliseconds(k * 2000 + 100));
    person.Update(milliseconds(k * 2000 + 1999), {0, 0}, 0.0);
  }
  EXPECT_NEAR(static_cast<double>(person.cues_missed()) / pairs, 0.3, 0.025);
  EXPECT_EQ(person.cues_acted() + person.cues_missed(), 2 * pairs);
}

TEST(CuePerception, StopsOnTheStopPatternAndTurnsAroundOnTheTurnPattern) {
  BeltGeometry g;
  CuePolicyOptions o;
  UserProfile profile;
  profile.latency_jitter_s = 0;
  profile.single_motor_sigma_deg = 0;
  CuePerception person(g, profile, 2);
  EXPECT_TRUE(person.walking());
  CueRequest stop;
  stop.stop = true;
  person.Feel(EncodeCue(g, o, stop), milliseconds(0));
  person.Update(milliseconds(500), {0, 0}, 0.0);
  EXPECT_FALSE(person.walking());
  CueRequest behind_right;
  behind_right.heading_error_rad = -150 * kDeg;
  person.Feel(EncodeCue(g, o, behind_right), milliseconds(1000));
  person.Update(milliseconds(1500), {0, 0}, 0.0);
  EXPECT_TRUE(person.walking());
  EXPECT_NEAR(person.believed_heading_rad(), -(std::numbers::pi - 0.01), 1e-9);
  EXPECT_TRUE(person.turn_in_place(0.0));
  EXPECT_TRUE(person.turn_in_place(-2.0));
  EXPECT_FALSE(person.turn_in_place(-3.1));  // within 5 degrees: walk on
  EXPECT_FALSE(person.turn_in_place(0.0));   // latched off until the next sharp cue
  // A sharp cue (edge motor, 75 degrees) also makes the person turn on the spot; a 45 degree one not.
  person.Feel(EncodeCue(g, o, Error(75)), milliseconds(1600));
  person.Update(milliseconds(2100), {0, 0}, 0.0);
  EXPECT_TRUE(person.turn_in_place(0.0));
  EXPECT_FALSE(person.turn_in_place(75 * kDeg));  // turned: walking again
  person.Feel(EncodeCue(g, o, Error(45)), milliseconds(2200));
  person.Update(milliseconds(2700), {0, 0}, 75 * kDeg);
  EXPECT_FALSE(person.turn_in_place(75 * kDeg));
  // Silence while walking means "on course": straight ahead from where the body faces.
  person.Feel(EncodeCue(g, o, CueRequest{}), milliseconds(3000));
  person.Update(milliseconds(3500), {0, 0}, -2.5);
  EXPECT_NEAR(person.believed_heading_rad(), -2.5, 1e-12);
  EXPECT_TRUE(person.walking());
}

TEST(CuePerception, AStandingPersonTurnsOnTheSpotBeforeSteppingOff) {
  BeltGeometry g;
  CuePolicyOptions o;
  UserProfile profile;
  profile.latency_jitter_s = 0;
  profile.single_motor_sigma_deg = 0;
  profile.starts_walking = false;
  CuePerception person(g, profile, 2);
  // 45 degrees while standing (> standing_turn_deg = 20): turn first, then walk.
  person.Feel(EncodeCue(g, o, Error(45)), milliseconds(0));
  person.Update(milliseconds(500), {0, 0}, 0.0);
  EXPECT_TRUE(person.walking());
  EXPECT_TRUE(person.turn_in_place(0.0));
  EXPECT_FALSE(person.turn_in_place(44 * kDeg));
  // The same cue while walking: walk on while turning.
  person.Feel(EncodeCue(g, o, Error(45)), milliseconds(1000));
  person.Update(milliseconds(1500), {0, 0}, 45 * kDeg);
  EXPECT_FALSE(person.turn_in_place(45 * kDeg));
  // 15 degrees after a stop: within standing_turn_deg, so the person steps off on a curve.
  CueRequest stop;
  stop.stop = true;
  person.Feel(EncodeCue(g, o, stop), milliseconds(2000));
  person.Update(milliseconds(2500), {0, 0}, 0.0);
  person.Feel(EncodeCue(g, o, Error(15)), milliseconds(3000));
  person.Update(milliseconds(3500), {0, 0}, 0.0);
  EXPECT_FALSE(person.turn_in_place(0.0));
  profile.standing_turn_deg = 1.0;
  EXPECT_THROW(CuePerception(g, profile, 1), wf::InputError);
}

TEST(CuePerception, SameSeedSameDecisions) {
  BeltGeometry g;
  UserProfile profile;
  CuePerception a(g, profile, 5), b(g, profile, 5), c(g, profile, 6);
  for (int i = 0; i < 10; ++i) {
    const BeltCommand cue = Cue({0, 1, 0, 0, 0, 0});
    const double x = a.Decode(cue).angle_rad;
    EXPECT_EQ(x, b.Decode(cue).angle_rad);
    EXPECT_NE(x, c.Decode(cue).angle_rad);
  }
}

TEST(UserProfile, ValidateAndPopulationDraws) {
  UserProfile p;
  p.reaction_latency_s = 0;
  try {
    p.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "user.reaction_latency_s = 0: must be in [0.05, 2]");
  }
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const UserProfile d = DrawUserProfile(rng);
    EXPECT_NO_THROW(d.Validate());
    EXPECT_GE(d.reaction_latency_s, 0.2);
    EXPECT_LE(d.reaction_latency_s, 0.7);
    EXPECT_GT(d.funnelled_sigma_deg, d.single_motor_sigma_deg);
  }
}

TEST(CuePerception, CaneRemembersWhatItTouchedForAWhile) {
  BeltGeometry g;
  UserProfile profile;
  profile.cane = true;
  profile.cane_memory_s = 2.0;
  CuePerception person(g, profile, 1);
  const std::vector<double> rays = person.CaneRayAngles();
  ASSERT_EQ(rays.size(), 7u);
  EXPECT_NEAR(rays.front(), -30 * kDeg, 1e-12);
  EXPECT_NEAR(rays.back(), 30 * kDeg, 1e-12);
  const std::vector<Eigen::Vector2d> hits = {{1.0, 0.0}, {1.02, 0.03}, {1.0, 0.5}};
  person.CaneTouches(hits, milliseconds(0));
  EXPECT_EQ(person.RememberedObstacles(milliseconds(1000)).size(), 2u);  // two spots
  EXPECT_EQ(person.RememberedObstacles(milliseconds(2500)).size(), 0u);
  profile.cane = false;
  CuePerception no_cane(g, profile, 1);
  no_cane.CaneTouches(hits, milliseconds(0));
  EXPECT_TRUE(no_cane.RememberedObstacles(milliseconds(0)).empty());
}

}  // namespace
}  // namespace belt_model

namespace belt_model {
namespace {

TEST(CuePerception, CautionCueSlowsThePersonUntilAnOrdinaryCueOrAStop) {
  BeltGeometry geometry;
  UserProfile profile;
  profile.latency_jitter_s = 0;
  profile.miss_probability = 0;
  CuePerception person(geometry, profile, 3);
  CuePolicyOptions options;
  CueRequest request = Error(40);
  request.caution = true;
  const BeltCommand caution = EncodeCue(geometry, options, request);
  ASSERT_EQ(caution.kind, BeltCommand::Kind::kCue);
  EXPECT_EQ(caution.motors[4].pulse, Pulse::kSlow);
  EXPECT_EQ(person.speed_scale(), 1.0);
  person.Feel(caution, milliseconds(0));
  person.Update(milliseconds(500), {0, 0}, 0.0);
  EXPECT_EQ(person.speed_scale(), 0.5);
  // "On course" keeps the pace; an ordinary cue restores the full speed.
  person.Feel(EncodeCue(geometry, options, Error(0)), milliseconds(600));
  person.Update(milliseconds(1100), {0, 0}, 0.0);
  EXPECT_EQ(person.speed_scale(), 0.5);
  person.Feel(EncodeCue(geometry, options, Error(40)), milliseconds(1200));
  person.Update(milliseconds(1700), {0, 0}, 0.0);
  EXPECT_EQ(person.speed_scale(), 1.0);
  person.Feel(caution, milliseconds(1800));
  person.Update(milliseconds(2300), {0, 0}, 0.0);
  CueRequest stop;
  stop.stop = true;
  person.Feel(EncodeCue(geometry, options, stop), milliseconds(2400));
  person.Update(milliseconds(2900), {0, 0}, 0.0);
  EXPECT_EQ(person.speed_scale(), 1.0);
  // The perceived direction of a caution cue has the same statistics as an ordinary one.
  CuePerception a(geometry, profile, 9), b(geometry, profile, 9);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.Decode(caution).angle_rad, b.Decode(EncodeCue(geometry, options, Error(40))).angle_rad);
  }
  profile.caution_speed_factor = 0;
  EXPECT_THROW(CuePerception(geometry, profile, 1), wf::InputError);
}

}  // namespace
}  // namespace belt_model
