// Localisation mode "vo": visual odometry alone, started from a known pose.
//
// The start is the pose given to the constructor or, when none is given, the first frame's own
// T_world_camera (the simulator's truth at the start, a log's ground truth): only that one frame's
// pose is read, never a later one. The estimate's plane position is the camera's; its heading is the
// camera's optical axis projected on the floor (world z up), as atan2. Frames where the odometry is
// lost give valid = false and the last good pose.
#pragma once

#include <memory>
#include <optional>

#include "navstack/localization.h"
#include "navstack/localization/visual_odometry.h"

namespace navstack {

class VoLocalizer : public Localizer {
 public:
  // `vo` must not be null. Throws wf::InputError from Update() when there is neither a start pose
  // nor a pose on the first frame.
  explicit VoLocalizer(std::unique_ptr<VisualOdometry> vo,
                       std::optional<Eigen::Isometry3d> T_world_camera_start = std::nullopt);
  PoseEstimate Update(const sensors::RgbdFrame& frame) override;
  std::string mode() const override { return "vo"; }
  // The odometry's own result for the last frame (covariance, status, reason, stage times).
  const VoResult& last_result() const { return last_; }

 private:
  std::unique_ptr<VisualOdometry> vo_;
  std::optional<Eigen::Isometry3d> start_;
  bool started_ = false;
  VoResult last_;
};

// The heading (rad, counter-clockwise from world +x) of a camera's optical axis on the floor plane.
double CameraHeadingRad(const Eigen::Isometry3d& T_world_camera);

}  // namespace navstack
