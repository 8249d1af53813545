// The head camera of an avatar in a generated building (MuJoCo + EGL, headless) reads the sign beside
// a room's door: standing 1.5 m in front of the door on the corridor side, facing the door with the
// sign's side of it in view, at 640x480 and at 320x240. With WF_DOOR_SIGN_DIR set, the frames are
// written there for a look.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navstack/door_sign.h"
#include "sim/avatar.h"
#include "sim/rgbd_renderer.h"
#include "tests/support/test_support.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"

namespace {

struct World {
  worlds::BuildingModel building;
  sim::MjModelPtr model;
};

World MakeWorld(const std::filesystem::path& dir) {
  worlds::PlanGeneratorOptions plan;
  plan.seed = 2;
  plan.layout = "double";
  plan.rooms = 10;
  worlds::BuildingModel building = worlds::BuildingModel::FromTruth(worlds::GeneratePlan(plan).truth);
  worlds::MjcfOptions mjcf;
  mjcf.texture_px = 64;
  mjcf.texture_seed = 2;
  const worlds::MjcfSummary written = worlds::WriteMjcfWorld(building, dir, mjcf);
  sim::MjModelPtr model = sim::LoadWorldWithAvatar(written.world_xml, sim::AvatarOptions{});
  return {std::move(building), std::move(model)};
}

struct Standing {
  std::string room;
  Eigen::Vector2d position_m;
  double heading_rad;
};

// 1.5 m in front of each room door's corridor face, facing the point between the door's centre and
// its sign (the sign alone is ~0.7 m beside the door: at 1.5 m, half a 55 degree view).
std::vector<Standing> InFrontOfDoors(const worlds::BuildingModel& b) {
  std::vector<Standing> out;
  for (const worlds::DoorPassage& d : b.doors()) {
    if (d.room.empty()) continue;
    const worlds::SignPlate* sign = nullptr;
    for (const worlds::SignPlate& s : b.signs()) {
      if (s.kind == "door" && s.text == d.room) sign = &s;
    }
    if (!sign) continue;
    const Eigen::Vector2d p = d.centre_m + d.to_corridor * (d.wall_thickness_m / 2 + 1.5);
    const Eigen::Vector2d look = 0.5 * (d.centre_m + sign->centre_m.head<2>()) - p;
    out.push_back({d.room, p, std::atan2(look.y(), look.x())});
  }
  return out;
}

class HeadCameraSigns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new World(MakeWorld(wftest::FreshTempDir("door_sign_sim") / "world"));
    reader_ = new navstack::DoorSignReader();
  }
  static void TearDownTestSuite() {
    delete reader_;
    delete world_;
  }
  // Reads the sign from each standing place at width x height; returns how many read their room.
  int ReadAll(int width, int height, int* tried) {
    const std::vector<Standing> places = InFrontOfDoors(world_->building);
    sim::RenderOptions render;
    render.width = width;
    render.height = height;
    sim::EglOptions egl;
    egl.log_choice = false;
    auto renderer = sim::RgbdRenderer::Create(*world_->model, render, egl);
    belt_model::BeltGeometry geometry;
    sim::AvatarOptions options;
    options.head_bob_m = 0.0;
    int ok = 0;
    *tried = 0;
    for (const Standing& s : places) {
      sim::MjDataPtr data = sim::MakeData(*world_->model);
      sim::Avatar avatar(*world_->model, *data, options, geometry, {}, 1, {s.position_m, s.heading_rad});
      mj_forward(world_->model.get(), data.get());
      const sensors::RgbdFrame f = renderer->RenderCamera(*data, avatar.head_camera_id());
      const std::vector<navstack::SignReading> r = reader_->Read(f.rgb);
      std::string texts;
      bool read = false;
      for (const navstack::SignReading& x : r) {
        texts += x.text + " ";
        read |= x.text == s.room;
      }
      ok += read;
      ++*tried;
      EXPECT_TRUE(read) << "room " << s.room << " at " << width << "x" << height << ": read \"" << texts << "\"";
      if (const char* dir = std::getenv("WF_DOOR_SIGN_DIR")) {
        cv::Mat bgr;
        cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite(std::string(dir) + "/" + s.room + "_" + std::to_string(width) + ".png", bgr);
      }
    }
    return ok;
  }
  static World* world_;
  static navstack::DoorSignReader* reader_;
};
World* HeadCameraSigns::world_ = nullptr;
navstack::DoorSignReader* HeadCameraSigns::reader_ = nullptr;

TEST_F(HeadCameraSigns, EveryRoomsSignReadsItsNumberAt640x480) {
  int tried = 0;
  const int ok = ReadAll(640, 480, &tried);
  EXPECT_GE(tried, 8);  // 10 rooms, each with a door of its own
  EXPECT_EQ(ok, tried);
}

TEST_F(HeadCameraSigns, EveryRoomsSignReadsItsNumberAt320x240) {
  int tried = 0;
  const int ok = ReadAll(320, 240, &tried);
  EXPECT_GE(tried, 8);
  EXPECT_EQ(ok, tried);
}

// Walking down the corridor toward a door: the sign on the wall beside the walker's path, seen
// obliquely from `along_m` before it, 0.9 m out from its wall (a corridor's middle). Returns how many
// of the doors' signs read their room.
int ReadFromCorridor(const World& w, navstack::DoorSignReader& reader, double along_m, int* tried) {
  sim::RenderOptions render;
  sim::EglOptions egl;
  egl.log_choice = false;
  auto renderer = sim::RgbdRenderer::Create(*w.model, render, egl);
  belt_model::BeltGeometry geometry;
  sim::AvatarOptions options;
  options.head_bob_m = 0.0;
  int ok = 0;
  *tried = 0;
  for (const worlds::SignPlate& s : w.building.signs()) {
    if (s.kind != "door") continue;
    const Eigen::Vector2d facing = s.facing, along(-facing.y(), facing.x());
    for (double side : {1.0, -1.0}) {
      const Eigen::Vector2d p = s.centre_m.head<2>() + 0.9 * facing - side * along_m * along;
      sim::MjDataPtr data = sim::MakeData(*w.model);
      const Eigen::Vector2d dir = side * along;
      sim::Avatar avatar(*w.model, *data, options, geometry, {}, 1, {p, std::atan2(dir.y(), dir.x())});
      mj_forward(w.model.get(), data.get());
      const sensors::RgbdFrame f = renderer->RenderCamera(*data, avatar.head_camera_id());
      bool read = false;
      for (const navstack::SignReading& x : reader.Read(f.rgb)) read |= x.text == s.text;
      ok += read;
      ++*tried;
      if (const char* dir_env = std::getenv("WF_DOOR_SIGN_DIR")) {
        cv::Mat bgr;
        cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite(std::string(dir_env) + "/corridor_" + s.text + (side > 0 ? "a" : "b") + ".png", bgr);
      }
    }
  }
  return ok;
}

TEST_F(HeadCameraSigns, SignsSeenObliquelyFromTheCorridorAreMostlyRead) {
  // 2 m before the sign and 0.9 m out: seen 66 degrees from its face, 24 degrees off the axis.
  int tried = 0;
  const int ok = ReadFromCorridor(*world_, *reader_, 2.0, &tried);
  std::printf("read %d of %d door signs from 2.0 m along the corridor\n", ok, tried);
  EXPECT_GE(tried, 16);
  EXPECT_GE(ok, tried / 2);
}

TEST_F(HeadCameraSigns, TheCheckSaysTheDoorSignMatchesFromARenderedFrame) {
  const Standing s = InFrontOfDoors(world_->building).front();
  sim::RenderOptions render;
  sim::EglOptions egl;
  egl.log_choice = false;
  auto renderer = sim::RgbdRenderer::Create(*world_->model, render, egl);
  belt_model::BeltGeometry geometry;
  sim::AvatarOptions options;
  sim::MjDataPtr data = sim::MakeData(*world_->model);
  sim::Avatar avatar(*world_->model, *data, options, geometry, {}, 1, {s.position_m, s.heading_rad});
  mj_forward(world_->model.get(), data.get());
  // The route's door goal: the door's centre, its approach goal where the walker stands.
  Eigen::Vector2d door_m = Eigen::Vector2d::Zero();
  for (const worlds::DoorPassage& d : world_->building.doors()) {
    if (d.room == s.room) door_m = d.centre_m;
  }
  const std::vector<navstack::GuidanceGoal> goals = {{s.position_m, "in front of the door of " + s.room, 0.0},
                                                     {door_m, "door of " + s.room, 1.5}};
  navstack::PoseEstimate pose;
  pose.position_m = s.position_m;
  pose.heading_rad = s.heading_rad;
  pose.valid = true;
  navstack::DoorSignCheck check;
  ASSERT_TRUE(check.Update(pose, goals, 0, std::chrono::seconds(1)).wants_frame);
  const sensors::RgbdFrame f = renderer->RenderCamera(*data, avatar.head_camera_id());
  const std::optional<navstack::SignEvent> e = check.Consume(f.rgb, f.intrinsics, pose, std::chrono::seconds(1));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->outcome, navstack::SignOutcome::kSignMatches);
  EXPECT_EQ(e->message, "Door sign reads " + s.room);
}

}  // namespace
