#include "navstack/localization.h"

#include <cmath>

#include "common/error.h"

namespace navstack {

PoseEstimate OracleLocalizer::Update(const sensors::RgbdFrame& frame) {
  const PoseReading r = sensor_.Read();
  PoseEstimate e;
  e.time = frame.timestamp;
  e.position_m = r.position_m;
  e.heading_rad = r.heading_rad;
  e.T_world_camera = r.T_world_waist_camera;
  e.valid = true;
  return e;
}

Eigen::Isometry3d LiftToFloor(const Eigen::Isometry2d& T) {
  Eigen::Isometry3d L = Eigen::Isometry3d::Identity();
  L.linear().topLeftCorner<2, 2>() = T.linear();
  L.translation().head<2>() = T.translation();
  return L;
}

MountedCameraLocalizer::MountedCameraLocalizer(std::unique_ptr<Localizer> inner, const Eigen::Isometry3d& T_body_camera)
    : inner_(std::move(inner)), T_body_camera_(T_body_camera), T_camera_body_(T_body_camera.inverse()) {
  WF_DEMAND(inner_ != nullptr);
}

PoseEstimate MountedCameraLocalizer::Update(const sensors::RgbdFrame& frame) {
  PoseEstimate e = inner_->Update(frame);
  const Eigen::Isometry3d T_world_body = e.T_world_camera * T_camera_body_;
  const Eigen::Vector3d forward = T_world_body.linear().col(0);
  e.position_m = T_world_body.translation().head<2>();
  e.heading_rad = std::atan2(forward.y(), forward.x());
  // The camera as the upright body on the floor carries it: the odometry's height, pitch and roll
  // drift, and obstacles found from its depth would rise out of the floor with them.
  const Eigen::Isometry2d T_floor_body(Eigen::Translation2d(e.position_m) * Eigen::Rotation2Dd(e.heading_rad));
  e.T_world_camera = LiftToFloor(T_floor_body) * T_body_camera_;
  return e;
}

}  // namespace navstack
