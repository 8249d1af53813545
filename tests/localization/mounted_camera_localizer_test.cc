// MountedCameraLocalizer: a camera pose tracked by the inner localizer becomes the body's floor pose.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "navstack/localization.h"

namespace navstack {
namespace {

// Reports a fixed camera pose, as an odometry that tracks the camera would.
class FixedCamera : public Localizer {
 public:
  explicit FixedCamera(const Eigen::Isometry3d& T_world_camera) : T_(T_world_camera) {}
  PoseEstimate Update(const sensors::RgbdFrame& frame) override {
    PoseEstimate e;
    e.time = frame.timestamp;
    e.T_world_camera = T_;
    e.position_m = T_.translation().head<2>();  // the camera's, not the body's
    e.valid = true;
    return e;
  }
  std::string mode() const override { return "vo"; }
  Eigen::Isometry3d T_;
};

Eigen::Isometry3d Body(double x, double y, double heading) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, 0;
  return T;
}

TEST(MountedCameraLocalizer, RecoversTheBodysFloorPoseFromAPitchedWaistCamera) {
  // The waist camera: 0.225 m ahead of the body's centre, 1.0 m up, pitched 20 degrees down.
  const double pitch = 20 * std::numbers::pi / 180;
  Eigen::Matrix3d R_body_camera;
  R_body_camera.col(2) = Eigen::Vector3d(std::cos(pitch), 0, -std::sin(pitch));  // optical axis
  R_body_camera.col(0) = Eigen::Vector3d(0, -1, 0);                               // image x: right
  R_body_camera.col(1) = R_body_camera.col(2).cross(R_body_camera.col(0));        // image y: down
  Eigen::Isometry3d T_body_camera = Eigen::Isometry3d::Identity();
  T_body_camera.linear() = R_body_camera;
  T_body_camera.translation() << 0.225, 0, 1.0;

  for (const double heading : {0.0, 1.0, -2.5, std::numbers::pi}) {
    const Eigen::Isometry3d T_world_body = Body(64.2, 8.95, heading);
    MountedCameraLocalizer loc(std::make_unique<FixedCamera>(T_world_body * T_body_camera), T_body_camera);
    sensors::RgbdFrame frame;
    frame.timestamp = std::chrono::milliseconds(40);
    const PoseEstimate e = loc.Update(frame);
    EXPECT_NEAR(e.position_m.x(), 64.2, 1e-9) << heading;
    EXPECT_NEAR(e.position_m.y(), 8.95, 1e-9) << heading;
    EXPECT_NEAR(std::remainder(e.heading_rad - heading, 2 * std::numbers::pi), 0.0, 1e-9) << heading;
    EXPECT_TRUE(e.valid);
    EXPECT_EQ(e.time, std::chrono::milliseconds(40));
    EXPECT_EQ(loc.mode(), "vo");
    // The camera itself stands 0.225 m ahead: the inner estimate alone would be off by that much.
    EXPECT_NEAR((e.T_world_camera.translation().head<2>() - e.position_m).norm(), 0.225, 1e-9);
  }
}

TEST(MountedCameraLocalizer, ReportsTheCameraOnTheUprightBodyNotTheOdometrysTilt) {
  // The odometry has drifted 3 degrees in pitch, 2 in roll and 0.15 m up: a floor point 3 m ahead,
  // placed from its camera, would stand 0.16 m high, an obstacle. The estimate's camera is the mount
  // on the floor pose, so the floor stays at z = 0.
  const double pitch = 20 * std::numbers::pi / 180;
  Eigen::Matrix3d R_body_camera;
  R_body_camera.col(2) = Eigen::Vector3d(std::cos(pitch), 0, -std::sin(pitch));
  R_body_camera.col(0) = Eigen::Vector3d(0, -1, 0);
  R_body_camera.col(1) = R_body_camera.col(2).cross(R_body_camera.col(0));
  Eigen::Isometry3d T_body_camera = Eigen::Isometry3d::Identity();
  T_body_camera.linear() = R_body_camera;
  T_body_camera.translation() << 0.225, 0, 1.0;
  const Eigen::Isometry3d T_world_body = Body(10.0, 4.0, 0.7);
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.linear() = (Eigen::AngleAxisd(2 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(-3 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  tilt.translation() << 0, 0, 0.15;
  MountedCameraLocalizer loc(std::make_unique<FixedCamera>(T_world_body * tilt * T_body_camera), T_body_camera);
  sensors::RgbdFrame frame;
  const PoseEstimate e = loc.Update(frame);
  EXPECT_NEAR((e.T_world_camera.translation() - (T_world_body * T_body_camera).translation()).norm(), 0.0, 0.02);
  EXPECT_NEAR(e.T_world_camera.translation().z(), 1.0, 1e-9);
  // The floor point the true camera sees 3 m ahead along its axis is on the floor for the estimate.
  const Eigen::Vector3d floor_w = T_world_body * Eigen::Vector3d(3.0, 0, 0);
  const Eigen::Vector3d in_true_camera = (T_world_body * T_body_camera).inverse() * floor_w;
  EXPECT_NEAR((e.T_world_camera * in_true_camera).z(), 0.0, 0.02);
  // The raw tilted camera would lift it well above the perception's floor band.
  EXPECT_GT(std::abs((T_world_body * tilt * T_body_camera * in_true_camera).z()), 0.1);
}

}  // namespace
}  // namespace navstack
