// The avatar's cameras render the world but not the avatar's own body (geom group 3).
#include <gtest/gtest.h>

#include "sim/avatar.h"
#include "sim/rgbd_renderer.h"
#include "tests/sim_avatar/avatar_world.h"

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

}  // namespace
}  // namespace sim
