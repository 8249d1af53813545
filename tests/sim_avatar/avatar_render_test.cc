// The avatar's cameras render the world but not the avatar's own body (geom group 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sensors/depth_io.h"
#include "sim/avatar.h"
#include "sim/rgbd_renderer.h"
#include "tests/sim_avatar/avatar_world.h"
#include "tests/sim_avatar/door_walks.h"
#include "tests/support/test_support.h"

namespace sim {
namespace {

TEST(AvatarRender, CamerasSeeTheCorridorNotTheirOwnBody) {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(sim_test::kCorridorAndRoom, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  Avatar avatar(*model, *data, options, geometry, {}, 1, {{1.0, 0.0}, 0.0});
  RenderOptions render;
  render.width = options.camera_width / 4;
  render.height = options.camera_height / 4;
  EglOptions egl;
  egl.log_choice = false;
  auto renderer = RgbdRenderer::Create(*model, render, egl);
  for (int cam : {avatar.head_camera_id(), avatar.waist_camera_id()}) {
    const sensors::RgbdFrame f = renderer->RenderCamera(*data, cam);
    double min_depth = 1e9;
    int valid = 0;
    for (int v = 0; v < f.depth_m.rows; ++v) {
      for (int u = 0; u < f.depth_m.cols; ++u) {
        const float d = f.depth_m.at<float>(v, u);
        if (d > 0) {
          ++valid;
          min_depth = std::min<double>(min_depth, d);
        }
      }
    }
    // Inside the capsule every pixel would be ~0.1-0.3 m away; the nearest real surface (floor in
    // front of the waist camera, the side walls) is further.
    EXPECT_GT(valid, f.depth_m.rows * f.depth_m.cols / 2) << cam;
    EXPECT_GT(min_depth, 0.5) << cam;
  }
}

TEST(AvatarRender, KinectSizedWaistCameraAt1mPitchedDownSeesTheFloorWhereGeometrySays) {
  AvatarOptions options;  // 640 x 480, waist camera 1.0 m high, 20 degrees down, head at 1.6 m
  options.head_bob_m = 0.0;
  MjModelPtr model = LoadModelFromString(InjectAvatar(sim_test::kCorridorAndRoom, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  Avatar avatar(*model, *data, options, geometry, {}, 1, {{1.0, 0.0}, 0.0});
  RenderOptions render;
  render.width = options.camera_width;
  render.height = options.camera_height;
  EglOptions egl;
  egl.log_choice = false;
  auto renderer = RgbdRenderer::Create(*model, render, egl);
  const sensors::RgbdFrame waist = renderer->RenderCamera(*data, avatar.waist_camera_id());
  ASSERT_EQ(waist.depth_m.cols, 640);
  ASSERT_EQ(waist.depth_m.rows, 480);
  // The optical axis meets the floor 1.0 / sin(20 deg) = 2.92 m away (depth is along the axis).
  const double pitch = options.waist_camera_pitch_deg * std::numbers::pi / 180.0;
  EXPECT_NEAR(waist.depth_m.at<float>(240, 320), options.waist_camera_height_m / std::sin(pitch), 0.03);
  // The head camera looks level down the corridor at the end wall (x = 12) from x = 1.1.
  const sensors::RgbdFrame head = renderer->RenderCamera(*data, avatar.head_camera_id());
  EXPECT_NEAR(head.depth_m.at<float>(240, 320), 12.0 - 1.1, 0.05);
}

TEST(AvatarRender, HeadCameraInAGeneratedBuildingAtADoor) {
  // Renders the head and waist cameras standing at a door's anchor, facing the door, in a generated
  // building; with WF_AVATAR_RENDER_DIR set, writes the images there for a look.
  const std::filesystem::path dir = wftest::FreshTempDir("avatar_render_building");
  sim_test::GeneratedBuilding b = sim_test::MakeGeneratedBuilding(11, "double", dir / "world", 1);
  ASSERT_FALSE(b.routes.empty());
  const sim_test::DoorRoute& r = b.routes.front();
  const Eigen::Vector2d to_door = r.points_m[1] - r.points_m[0];
  MjDataPtr data = MakeData(*b.model);
  belt_model::BeltGeometry geometry;
  AvatarOptions options;
  Avatar avatar(*b.model, *data, options, geometry, {}, 1,
                {r.points_m[0], std::atan2(to_door.y(), to_door.x())});
  RenderOptions render;
  EglOptions egl;
  egl.log_choice = false;
  auto renderer = RgbdRenderer::Create(*b.model, render, egl);
  const sensors::RgbdFrame head = renderer->RenderCamera(*data, avatar.head_camera_id());
  const sensors::RgbdFrame waist = renderer->RenderCamera(*data, avatar.waist_camera_id());
  // Straight ahead through the 0.9-1 m gap: the room beyond, further than the door's wall.
  EXPECT_GT(head.depth_m.at<float>(240, 320), 0.7 + 1.0);
  if (const char* out = std::getenv("WF_AVATAR_RENDER_DIR")) {
    cv::Mat bgr;
    cv::cvtColor(head.rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(std::string(out) + "/head.png", bgr);
    cv::cvtColor(waist.rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(std::string(out) + "/waist.png", bgr);
  }
}

}  // namespace
}  // namespace sim
