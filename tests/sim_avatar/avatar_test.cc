#include "sim/avatar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "belt_model/cue_policy.h"
#include "common/error.h"
#include "sim/sim_belt.h"
#include "tests/sim_avatar/avatar_world.h"
#include "tests/sim_avatar/guided_walk.h"
#include "tests/support/test_support.h"

namespace sim {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
constexpr double kDeg = std::numbers::pi / 180.0;

// The route: along the corridor's right half, a stop-and-turn in front of the 1 m door (centre
// (5.5, 1.05)), through it on its normal and on to a point inside the room.
const std::vector<Eigen::Vector2d> kDoorRoute = {
    {1.0, -0.6}, {5.5, -0.6}, {5.5, 1.05}, {5.5, 2.2}, {6.5, 2.8}};

sim_test::GuidedRun WalkDoorRoute(uint32_t seed, double sigma_deg) {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(sim_test::kCorridorAndRoom, options));
  belt_model::UserProfile profile;  // defaults: 10 deg error, 0.4 s latency, 1.2 m/s
  profile.single_motor_sigma_deg = sigma_deg;
  sim_test::GuideOptions guide;  // nearest-motor policy, cues from the true pose at 30 Hz
  guide.door_point = 2;
  guide.max_s = 40.0;
  return sim_test::WalkRoute(*model, kDoorRoute, 0.0, profile, seed, guide, options);
}

bool Succeeded(const sim_test::GuidedRun& run) {
  return run.collisions.empty() && run.stopped &&
         (run.final_position_m - kDoorRoute.back()).norm() < 0.6 && run.final_position_m.y() > 1.5;
}

TEST(Avatar, WalksFromTheCorridorThroughTheDoorIntoTheRoomWithoutCollision) {
  // A user who localises the motors well (3 degrees): every run gets through.
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    const sim_test::GuidedRun run = WalkDoorRoute(seed, /*sigma_deg=*/3.0);
    EXPECT_TRUE(run.collisions.empty())
        << "seed " << seed << ": hit " << run.collisions.front().geom << " at "
        << run.collisions.front().position_m.transpose();
    EXPECT_TRUE(run.stopped) << seed;
    EXPECT_LT((run.final_position_m - kDoorRoute.back()).norm(), 0.6)
        << "seed " << seed << " ended at " << run.final_position_m.transpose();
    EXPECT_GT(run.final_position_m.y(), 1.5) << "inside the room";
    EXPECT_GT(run.commands, 3);
  }
}

TEST(Avatar, TheDefaultUserGetsThroughTheDoorMostOfTheTime) {
  // With the default 10 degree localisation error, the guide's stops ahead of the reaction time,
  // caution (slow) cues near the door and the person's turn on the spot from standing bring most
  // seeds through the 1 m door; the rest brush a jamb. Pinned so that changes that move it show up.
  int ok = 0;
  for (uint32_t seed = 1; seed <= 20; ++seed) ok += Succeeded(WalkDoorRoute(seed, 10.0));
  std::cout << "default user, inline door: " << ok << " / 20\n";
  EXPECT_GE(ok, 16);
}

constexpr char kWallAhead[] = R"(
<mujoco><option timestep="0.002"/><worldbody>
  <geom name="floor" type="plane" size="10 10 0.1"/>
  <geom name="wall" type="box" size="0.05 3 1.35" pos="3.05 0 1.35"/>
</worldbody></mujoco>)";

TEST(Avatar, WalkerDrivenAtAWallCollidesIsStoppedAndTheCollisionIsCounted) {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(kWallAhead, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  belt_model::UserProfile profile;  // walks straight ahead with no cue
  Avatar avatar(*model, *data, options, geometry, profile, 1, {{0.0, 0.0}, 0.0});
  double max_x = -1e9;
  while (avatar.time() < milliseconds(6000)) {
    avatar.Step();
    max_x = std::max(max_x, avatar.pose().position_m.x());
  }
  ASSERT_GE(avatar.touches().size(), 1u);
  const Touch& c = avatar.touches().front();
  EXPECT_EQ(c.geom, "wall");
  EXPECT_NEAR(c.position_m.x(), 3.0, 0.03);
  EXPECT_NEAR(c.position_m.y(), 0.0, 0.05);
  // 2.75 m to walk at 1.2 m/s.
  EXPECT_NEAR(std::chrono::duration<double>(c.start).count(), 2.75 / 1.2, 0.05);
  EXPECT_NEAR(c.speed_mps, 1.2, 0.05) << "walked straight into it";
  EXPECT_GT(c.depth_m, 0.0);
  EXPECT_LT(c.depth_m, 0.01) << "pushed out every step: at most a step's walk (2.4 mm) deep";
  const std::vector<ContactEvent> events = MergeContacts(avatar.touches());
  ASSERT_EQ(events.size(), 1u) << "pressing on the wall is one scrape";
  EXPECT_EQ(events[0].kind, ContactKind::kScrape);
  EXPECT_NEAR(std::chrono::duration<double>(events[0].end).count(), 6.0, 0.01) << "still pressing";
  // It never got through: the capsule's front stays at the wall's face (x = 3.0).
  EXPECT_LT(max_x + options.radius_m, 3.0 + 0.03);
  EXPECT_TRUE(avatar.in_contact());
  const double x_before = avatar.pose().position_m.x();
  avatar.Advance(milliseconds(1000));
  EXPECT_NEAR(avatar.pose().position_m.x(), x_before, 0.01) << "stopped";
}

TEST(Avatar, CamerasSitWhereTheOptionsSayAndMatchMujoco) {
  AvatarOptions options;
  options.head_bob_m = 0.0;
  MjModelPtr model = LoadModelFromString(InjectAvatar(kWallAhead, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  Avatar avatar(*model, *data, options, geometry, {}, 1, {{1.0, -2.0}, 90 * kDeg});
  mj_forward(model.get(), data.get());
  const AvatarPose pose = avatar.pose();
  EXPECT_NEAR(pose.T_world_head_camera.translation().z(), 1.6, 1e-9);
  EXPECT_NEAR(pose.T_world_waist_camera.translation().z(), 1.0, 1e-9);
  // Waist camera looks along the heading (+y here), 20 degrees down.
  const Eigen::Vector3d forward = pose.T_world_waist_camera.linear().col(2);
  EXPECT_NEAR(forward.y(), std::cos(20 * kDeg), 1e-9);
  EXPECT_NEAR(forward.z(), -std::sin(20 * kDeg), 1e-9);
  // MuJoCo's camera frame is x right, y up, looking along -z: OpenCV's with y and z flipped.
  for (auto [id, T] : {std::pair{avatar.head_camera_id(), pose.T_world_head_camera},
                       std::pair{avatar.waist_camera_id(), pose.T_world_waist_camera}}) {
    const Eigen::Vector3d p(data->cam_xpos[3 * id], data->cam_xpos[3 * id + 1],
                            data->cam_xpos[3 * id + 2]);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = data->cam_xmat[9 * id + 3 * r + c];
    EXPECT_LT((p - T.translation()).norm(), 1e-9);
    EXPECT_LT((R * Eigen::Vector3d(1, -1, -1).asDiagonal() - T.linear()).norm(), 1e-6);
    EXPECT_NEAR(model->cam_fovy[id], 43.0, 1e-9);
  }
  EXPECT_NEAR(HorizontalFovDeg(43.0, 640, 480), 55.5, 0.1);
}

TEST(Avatar, HeadBobsWhileWalking) {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(kWallAhead, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  Avatar avatar(*model, *data, options, geometry, {}, 1, {{-5.0, 0.0}, 0.0});
  double lo = 9, hi = -9;
  while (avatar.time() < milliseconds(2000)) {
    avatar.Step();
    const double z = avatar.pose().T_world_head_camera.translation().z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  EXPECT_NEAR(hi - lo, 2 * options.head_bob_m, 0.005);
}

constexpr char kBoxInCorridor[] = R"(
<mujoco><option timestep="0.002"/><worldbody>
  <geom name="floor" type="plane" size="10 10 0.1"/>
  <geom name="box" type="box" size="0.25 0.25 0.4" pos="3 -0.1 0.4"/>
</worldbody></mujoco>)";

TEST(Avatar, CaneLetsTheWalkerFeelAndAvoidAnObstacleItCannotSee) {
  auto walk = [](bool cane) {
    AvatarOptions options;
    MjModelPtr model = LoadModelFromString(InjectAvatar(kBoxInCorridor, options));
    MjDataPtr data = MakeData(*model);
    belt_model::BeltGeometry geometry;
    belt_model::UserProfile profile;
    profile.cane = cane;
    Avatar avatar(*model, *data, options, geometry, profile, 1, {{0.0, 0.0}, 0.0});
    avatar.Advance(milliseconds(6000));
    return std::pair{avatar.touches().size(), avatar.pose().position_m};
  };
  const auto [hits_without, end_without] = walk(false);
  const auto [hits_with, end_with] = walk(true);
  EXPECT_GE(hits_without, 1u);
  EXPECT_EQ(hits_with, 0u);
  EXPECT_GT(end_with.x(), 4.0) << "walked past the box";
}

TEST(Avatar, InjectsIntoTheShippedDemoWorld) {
  AvatarOptions options;
  MjModelPtr model = LoadWorldWithAvatar(wftest::SourceDir() / "worlds/demo/demo.xml", options);
  EXPECT_GE(RequireId(*model, mjOBJ_CAMERA, "avatar_waist"), 0);
  EXPECT_GE(RequireId(*model, mjOBJ_CAMERA, "corridor"), 0);
  EXPECT_EQ(model->geom_group[RequireId(*model, mjOBJ_GEOM, "avatar_body")], 3);
  EXPECT_THROW(InjectAvatar("<mujoco></mujoco>", options), wf::InputError);
  options.radius_m = 0;
  try {
    AvatarMjcf(options);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "avatar.radius_m = 0: must be in [0.1, 0.5]");
  }
}

TEST(SimBelt, HandsCommandsToThePersonAndTurnsOffWithoutHeartbeat) {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(kWallAhead, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  belt_model::UserProfile profile;
  profile.latency_jitter_s = 0;
  profile.single_motor_sigma_deg = 0;
  Avatar avatar(*model, *data, options, geometry, profile, 1, {{-5.0, 0.0}, 0.0});
  SimBelt belt(avatar);
  EXPECT_EQ(belt.motor_count(), 6);
  belt_model::BeltCommand cue;
  cue.kind = belt_model::BeltCommand::Kind::kCue;
  cue.motors.assign(6, {});
  cue.motors[5].intensity = 1.0;
  belt.Send(cue, avatar.time());
  avatar.Advance(milliseconds(420));
  EXPECT_NEAR(avatar.perception().believed_heading_rad(), 75 * kDeg, 5 * kDeg);
  belt.Heartbeat(milliseconds(300));
  belt.Poll(milliseconds(700));
  EXPECT_FALSE(belt.timed_out());
  belt.Poll(milliseconds(801));
  EXPECT_TRUE(belt.timed_out());
  EXPECT_EQ(belt.current().kind, belt_model::BeltCommand::Kind::kOff);
  cue.motors.resize(3);
  EXPECT_THROW(belt.Send(cue, milliseconds(900)), wf::InputError);
}

}  // namespace
}  // namespace sim
