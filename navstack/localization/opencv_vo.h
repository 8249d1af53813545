// The OpenCV contrib rgbd module's odometry (Debian's libopencv-contrib-dev) behind VisualOdometry, so
// that ours is measured against it on the same frames: RgbdOdometry (dense photometric), ICPOdometry
// (dense point-to-plane ICP) and RgbdICPOdometry (both). Each aligns the frame to the last good frame
// (frame to frame). `lost` when OpenCV's compute() fails (too few points, or its own 0.15 m / 15 deg
// per-frame bound) or MotionLimits rejects the motion; the reference frame is then kept.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "navstack/localization/visual_odometry.h"

namespace navstack {

struct OpenCvVoOptions {
  VoMethod method = VoMethod::kOpenCvRgbd;  // one of the three OpenCV methods
  // The same depth range as ours (FeatureVoOptions), so both see the same pixels.
  double min_depth_m = 0.4;       // > 0
  double max_depth_m = 5.0;       // (min_depth_m, 20]
  double max_depth_diff_m = 0.07; // OpenCV's default correspondence gate, > 0
  double max_points_part = 0.07;  // OpenCV's default share of pixels used, (0, 1]
  MotionLimits limits;
  void Validate() const;  // throws wf::InputError naming the field
};

class OpenCvVo : public VisualOdometry {
 public:
  explicit OpenCvVo(const OpenCvVoOptions& options);
  VoMethod method() const override { return options_.method; }

 private:
  void DoReset() override;
  VoResult DoTrack(const sensors::RgbdFrame& frame) override;

  OpenCvVoOptions options_;
  cv::Ptr<cv::rgbd::Odometry> odometry_;
  sensors::CameraIntrinsics intrinsics_;  // what odometry_'s camera matrix was set from
  bool have_intrinsics_ = false;
  cv::Ptr<cv::rgbd::OdometryFrame> reference_;  // the last good frame
  Eigen::Isometry3d T_reference_ = Eigen::Isometry3d::Identity();
  double t_reference_s_ = 0;
};

}  // namespace navstack
