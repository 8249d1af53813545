#include "belt_model/belt_geometry.h"

#include <gtest/gtest.h>

#include <numbers>

#include "belt_model/recording_belt.h"
#include "common/error.h"

namespace belt_model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(BeltGeometry, DefaultIsSixMotorsOverTheFront180Degrees) {
  BeltGeometry g;
  ASSERT_EQ(g.motor_count(), 6);
  const double expected[] = {-75, -45, -15, 15, 45, 75};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(g.motor_angle_rad(i), expected[i] * kDeg, 1e-12);
}

TEST(BeltGeometry, NearestMotorAndBracket) {
  BeltGeometry g;
  EXPECT_EQ(g.NearestMotor(0.0 * kDeg), 2);  // tie between -15 and +15 goes to the lower index
  EXPECT_EQ(g.NearestMotor(20 * kDeg), 3);
  EXPECT_EQ(g.NearestMotor(31 * kDeg), 4);
  EXPECT_EQ(g.NearestMotor(-170 * kDeg), 0);
  EXPECT_EQ(g.NearestMotor(170 * kDeg), 5);
  const MotorPair p = g.Bracket(25 * kDeg);
  EXPECT_EQ(p.low, 3);
  EXPECT_EQ(p.high, 4);
  EXPECT_NEAR(p.weight_high, 1.0 / 3.0, 1e-12);
  const MotorPair edge = g.Bracket(-80 * kDeg);
  EXPECT_EQ(edge.low, 0);
  EXPECT_EQ(edge.high, 0);
}

TEST(BeltGeometry, ValidateNamesTheField) {
  BeltGeometryOptions o;
  o.motor_angles_deg = {};
  try {
    BeltGeometry g(o);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "belt.motor_angles_deg has 0 motors: must be in [1, 16]");
  }
  o.motor_angles_deg = {10, 0};
  try {
    BeltGeometry g(o);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "belt.motor_angles_deg[1] = 0: must be greater than the previous motor's angle");
  }
  o.motor_angles_deg = {-90, 0, 90, 200};
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.motor_angles_deg = {-60, 0, 60};
  EXPECT_EQ(BeltGeometry(o).motor_count(), 3);
}

TEST(RecordingBelt, RecordsCommandsWithTimesAndRejectsBadOnes) {
  RecordingBelt belt(6);
  BeltCommand c;
  c.kind = BeltCommand::Kind::kCue;
  c.motors.assign(6, {});
  c.motors[2].intensity = 0.5;
  belt.Send(c, std::chrono::milliseconds(100));
  belt.Send(c, std::chrono::milliseconds(200));
  belt.Heartbeat(std::chrono::milliseconds(250));
  c.motors[2].intensity = 1.5;
  EXPECT_THROW(belt.Send(c, std::chrono::milliseconds(300)), wf::InputError);
  c.motors.resize(5);
  c.motors[2].intensity = 0.5;
  EXPECT_THROW(belt.Send(c, std::chrono::milliseconds(300)), wf::InputError);
  ASSERT_EQ(belt.commands().size(), 2u);
  EXPECT_EQ(belt.commands()[1].time, std::chrono::milliseconds(200));
  EXPECT_EQ(belt.changes(), 1);
  ASSERT_EQ(belt.heartbeats().size(), 1u);
  EXPECT_EQ(belt.last().motors[2].intensity, 0.5);
}

}  // namespace
}  // namespace belt_model
