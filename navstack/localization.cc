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

MountedCameraLocalizer::MountedCameraLocalizer(std::unique_ptr<Localizer> inner, const Eigen::Isometry3d& T_body_camera)
    : inner_(std::move(inner)), T_camera_body_(T_body_camera.inverse()) {
  WF_DEMAND(inner_ != nullptr);
}

PoseEstimate MountedCameraLocalizer::Update(const sensors::RgbdFrame& frame) {
  PoseEstimate e = inner_->Update(frame);
  const Eigen::Isometry3d T_world_body = e.T_world_camera * T_camera_body_;
  const Eigen::Vector3d forward = T_world_body.linear().col(0);
  e.position_m = T_world_body.translation().head<2>();
  e.heading_rad = std::atan2(forward.y(), forward.x());
  return e;
}

}  // namespace navstack
