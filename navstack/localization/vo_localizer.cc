#include "navstack/localization/vo_localizer.h"

#include <cmath>

#include "common/error.h"

namespace navstack {

double CameraHeadingRad(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector3d forward = T_world_camera.linear().col(2);
  return std::atan2(forward.y(), forward.x());
}

VoLocalizer::VoLocalizer(std::unique_ptr<VisualOdometry> vo,
                         std::optional<Eigen::Isometry3d> T_world_camera_start)
    : vo_(std::move(vo)), start_(T_world_camera_start) {
  WF_DEMAND(vo_ != nullptr);
}

PoseEstimate VoLocalizer::Update(const sensors::RgbdFrame& frame) {
  if (!started_) {
    if (!start_) start_ = frame.T_world_camera;
    if (!start_) {
      throw wf::InputError("localization vo: no start pose (none given and the first frame has none)");
    }
    vo_->Reset(*start_);
    started_ = true;
  }
  last_ = vo_->Track(frame);
  PoseEstimate e;
  e.time = frame.timestamp;
  e.T_world_camera = last_.T_world_camera;
  e.position_m = last_.T_world_camera.translation().head<2>();
  e.heading_rad = CameraHeadingRad(last_.T_world_camera);
  e.valid = last_.status == VoStatus::kOk;
  e.confidence = e.valid ? 1.0 : 0.0;  // odometry has no measure of its own drift
  return e;
}

}  // namespace navstack
