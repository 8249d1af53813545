// The render slice on whatever EGL this machine has (llvmpipe on CI): metric depth, geometry,
// colour, determinism.
#include "sim/rgbd_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "common/error.h"
#include "sim/mujoco_model.h"
#include "sim/rendered_rgbd_source.h"
#include "tests/support/test_support.h"

namespace sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A camera at (0, 0, 1) looking along +x; a large wall whose front face is at x = 4.65 m; a red box
// whose near face is at x = 2 m, spanning y in [0.2, 0.6] (left of the axis) and z in [0.8, 1.2].
constexpr char kWallAndBox[] = R"(
<mujoco>
  <statistic extent="10" center="0 0 1"/>
  <visual><map znear="0.01" zfar="5"/></visual>
  <asset>
    <material name="red" rgba="1 0 0 1" emission="1" specular="0"/>
    <material name="grey" rgba="0.5 0.5 0.5 1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="wall" type="box" size="0.05 6 6" pos="4.70 0 1" material="grey"/>
    <geom name="box" type="box" size="0.2 0.2 0.2" pos="2.2 0.4 1" material="red"/>
    <camera name="front" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="45"/>
  </worldbody>
</mujoco>)";

// A camera 1.2 m above an infinite-looking floor, pitched 30 degrees down.
constexpr char kFloor[] = R"(
<mujoco>
  <statistic extent="10" center="0 0 0"/>
  <visual><map znear="0.01" zfar="5"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="20 20 0.1" rgba="0.6 0.6 0.6 1"/>
    <camera name="down" pos="0 0 1.2" xyaxes="0 -1 0 0.5 0 0.8660254" fovy="45"/>
  </worldbody>
</mujoco>)";

struct Scene {
  explicit Scene(const char* xml, RenderOptions options = {})
      : model(LoadModelFromString(xml)), data(MakeData(*model)) {
    mj_forward(model.get(), data.get());
    renderer = RgbdRenderer::Create(*model, options);
  }
  sensors::RgbdFrame Render(const char* camera) {
    return renderer->RenderCamera(*data, RequireId(*model, mjOBJ_CAMERA, camera));
  }
  MjModelPtr model;
  MjDataPtr data;
  std::unique_ptr<RgbdRenderer> renderer;
};

TEST(RgbdRenderer, WallAtKnownDistanceReadsThatDistance) {
  Scene s(kWallAndBox);
  const sensors::RgbdFrame f = s.Render("front");
  ASSERT_EQ(f.depth_m.type(), CV_32FC1);
  ASSERT_EQ(f.depth_m.cols, 640);
  ASSERT_EQ(f.depth_m.rows, 480);
  int wall_pixels = 0;
  double worst = 0.0;
  for (int v = 0; v < f.depth_m.rows; ++v) {
    for (int u = 0; u < f.depth_m.cols; ++u) {
      const float z = f.depth_m.at<float>(v, u);
      if (z > 3.0f) {  // the wall (the box is at 2 m)
        ++wall_pixels;
        worst = std::max(worst, std::abs(z - 4.65));
      }
    }
  }
  EXPECT_GT(wall_pixels, 640 * 480 * 9 / 10);
  EXPECT_LT(worst, 0.005) << "wall depth error";
}

TEST(RgbdRenderer, BoxFaceHasItsColourWhereProjectionPutsIt) {
  Scene s(kWallAndBox);
  const sensors::RgbdFrame f = s.Render("front");
  // Face corners in the camera frame: x = -y_world in [-0.6, -0.2], y = 1 - z_world in [-0.2, 0.2],
  // z = 2 m. Project the face centre, a point just inside its right edge, and one just outside its left
  // edge (outside the right edge the box's own side face is in view; beyond the left edge it is not).
  const sensors::CameraIntrinsics& k = f.intrinsics;
  const Eigen::Vector2d centre = k.Project({-0.4, 0.0, 2.0});
  const Eigen::Vector2d outside_left = k.Project({-0.6 - 0.03, 0.0, 2.0});
  const Eigen::Vector2d inside_right = k.Project({-0.2 - 0.03, 0.0, 2.0});
  auto rgb = [&](const Eigen::Vector2d& px) {
    return f.rgb.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  };
  for (const Eigen::Vector2d& px : {centre, inside_right}) {
    const cv::Vec3b c = rgb(px);
    EXPECT_GT(c[0], 200) << "red at " << px.transpose();
    EXPECT_LT(c[1], 40);
    EXPECT_LT(c[2], 40);
    EXPECT_NEAR(f.depth_m.at<float>(static_cast<int>(std::lround(px.y())),
                                    static_cast<int>(std::lround(px.x()))),
                2.0, 0.005);
  }
  const cv::Vec3b wall = rgb(outside_left);
  EXPECT_LT(wall[0], 200) << "the wall beside the box is not red";
  EXPECT_NEAR(f.depth_m.at<float>(static_cast<int>(std::lround(outside_left.y())),
                                  static_cast<int>(std::lround(outside_left.x()))),
              4.65, 0.005);
}

TEST(RgbdRenderer, FloorUnprojectsToThePlaneZEqualsZero) {
  Scene s(kFloor);
  const sensors::RgbdFrame f = s.Render("down");
  ASSERT_TRUE(f.T_world_camera);
  std::vector<Eigen::Vector3d> points;
  double worst_z = 0.0;
  for (int v = 0; v < f.depth_m.rows; v += 4) {
    for (int u = 0; u < f.depth_m.cols; u += 4) {
      const float z = f.depth_m.at<float>(v, u);
      if (z <= 0.0f) continue;
      const Eigen::Vector3d p_world = *f.T_world_camera * f.intrinsics.Unproject(u, v, z);
      if (p_world.head<2>().norm() > 15.0) continue;  // the plane's finite edge
      points.push_back(p_world);
      worst_z = std::max(worst_z, std::abs(p_world.z()));
    }
  }
  ASSERT_GT(points.size(), 5000u);
  EXPECT_LT(worst_z, 0.005) << "floor points off z = 0";
  // Least-squares plane fit: the residual is what a perception stage would see.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d normal = eig.eigenvectors().col(0);
  double rms = 0.0;
  for (const auto& p : points) rms += std::pow(normal.dot(p - mean), 2);
  rms = std::sqrt(rms / static_cast<double>(points.size()));
  EXPECT_LT(rms, 0.005);
  EXPECT_GT(std::abs(normal.z()), 0.9999);
}

TEST(RgbdRenderer, RenderingTwiceIsByteIdentical) {
  Scene a(kWallAndBox);
  const sensors::RgbdFrame f1 = a.Render("front");
  const sensors::RgbdFrame f2 = a.Render("front");
  Scene b(kWallAndBox);
  const sensors::RgbdFrame f3 = b.Render("front");
  for (const sensors::RgbdFrame* f : {&f2, &f3}) {
    EXPECT_EQ(cv::norm(f1.rgb, f->rgb, cv::NORM_INF), 0.0);
    EXPECT_EQ(std::memcmp(f1.depth_m.data, f->depth_m.data, f1.depth_m.total() * sizeof(float)), 0);
  }
}

TEST(RgbdRenderer, PoseRenderMatchesTheNamedCamera) {
  Scene s(kWallAndBox);
  const sensors::RgbdFrame named = s.Render("front");
  const sensors::RgbdFrame posed =
      s.renderer->RenderPose(*s.data, CameraPoseFromYawPitch({0, 0, 1}, 0.0, 0.0), 45 * kDeg);
  EXPECT_TRUE(named.T_world_camera->isApprox(*posed.T_world_camera, 1e-9));
  EXPECT_EQ(cv::norm(named.rgb, posed.rgb, cv::NORM_INF), 0.0);
}

TEST(RgbdRenderer, SmallResolutionGivesScaledIntrinsics) {
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.shadows = false;
  Scene s(kWallAndBox, o);
  const sensors::RgbdFrame f = s.Render("front");
  EXPECT_EQ(f.rgb.cols, 320);
  EXPECT_EQ(f.rgb.rows, 240);
  EXPECT_NEAR(f.intrinsics.fy, 120.0 / std::tan(22.5 * kDeg), 1e-9);
  EXPECT_NEAR(f.depth_m.at<float>(5, 5), 4.65, 0.005);
}

TEST(RgbdRenderer, OptionsAreValidatedWithTheFieldName) {
  RenderOptions o;
  o.width = 0;
  try {
    o.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "render.width = 0: must be in [1, 4096] pixels");
  }
  o.width = 100000;
  EXPECT_THROW(o.Validate(), wf::InputError);
  // A command names the flag that set the field, then the field.
  o.width = 640;
  o.height = 100000;
  try {
    o.Validate({{"width", "--width"}, {"height", "--height"}});
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "--height = 100000: must be in [1, 4096] pixels (render.height)");
  }
  o.height = 480;
  o.plane_grid_m = -0.5;
  try {
    o.Validate({{"width", "--width"}});
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "render.plane_grid_m = -0.5: must be a finite value >= 0 m");
  }
}

TEST(RgbdRenderer, LinearDepthInvertsTheProjection) {
  const double n = 0.1, f = 50.0;
  for (double z : {0.1, 0.5, 1.0, 4.65, 20.0}) {
    const double d = (1 / n - 1 / z) / (1 / n - 1 / f);
    EXPECT_NEAR(LinearDepthFromBuffer(d, n, f), z, 1e-9 * z);
  }
  EXPECT_EQ(LinearDepthFromBuffer(1.0, n, f), 0.0);
}

TEST(EglContext, SurfacelessAndDevicePlatformsBothWork) {
  for (EglPlatform p : {EglPlatform::kSurfaceless, EglPlatform::kDevice}) {
    EglOptions o;
    o.platform = p;
    o.allow_env_override = false;
    o.log_choice = false;
    std::unique_ptr<EglContext> ctx = EglContext::Create(o);
    ASSERT_TRUE(ctx);
    EXPECT_FALSE(ctx->description().empty());
  }
}

TEST(RenderedRgbdSource, ConformsToTheSourceContract) {
  MjModelPtr m = LoadModelFromString(kWallAndBox);
  RenderedSourceOptions o;
  o.render.width = 160;
  o.render.height = 120;
  o.max_frames = 3;
  RenderedRgbdSource source(*m, "front", o);
  EXPECT_EQ(source.name(), "sim:front");
  std::vector<sensors::Timestamp> stamps;
  while (auto f = source.Next()) {
    EXPECT_EQ(f->intrinsics, source.intrinsics());
    ASSERT_TRUE(f->T_world_camera);
    stamps.push_back(f->timestamp);
  }
  ASSERT_EQ(stamps.size(), 3u);
  EXPECT_NEAR(std::chrono::duration<double>(stamps[1] - stamps[0]).count(), 1.0 / 30, 0.003);
  EXPECT_THROW(RenderedRgbdSource(*m, "nope", o), wf::InputError);
}

}  // namespace
}  // namespace sim
