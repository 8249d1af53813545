// RGB-D visual odometry: one interface, four methods measured side by side on the same frames.
//
//   wayfinder        ours (feature_vo.h): Shi-Tomasi corners with depth-noise covariances aligned by
//                    ICP to a persistent, bounded model of 3-D features (Dryanovski, Valenti, Xiao,
//                    ICRA 2013), with Kalman updates of the model and zero-velocity detection
//   opencv-rgbd      OpenCV contrib rgbd::RgbdOdometry (dense photometric, Steinbruecker et al. 2011)
//   opencv-icp       rgbd::ICPOdometry (dense point-to-plane ICP, KinectFusion style)
//   opencv-rgbd-icp  rgbd::RgbdICPOdometry (both terms)
// The OpenCV methods align each frame to the previous one (frame to frame).
//
// Frames: poses are T_world_camera with the OpenCV camera frame (x right, y down, z forward) in the
// world the caller chose through Reset(); the first tracked frame sits at that pose.
// Failure is a status: `lost` with a reason (too few features or correspondences, an alignment that
// did not converge, a motion no walking person makes) and the pose of the last good frame. The caller
// decides what to do; the next frame is tracked again from the last good pose (ours restarts
// tracking when the model cannot be re-matched after a loss: see feature_vo.h).
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sensors/rgbd_frame.h"

namespace navstack {

enum class VoStatus { kOk, kLost };
const char* ToString(VoStatus status);  // "ok", "lost"

enum class VoMethod { kWayfinder, kOpenCvRgbd, kOpenCvIcp, kOpenCvRgbdIcp };
const char* ToString(VoMethod method);  // "wayfinder", "opencv-rgbd", "opencv-icp", "opencv-rgbd-icp"
// Throws wf::InputError naming `what` and the accepted names.
VoMethod ParseVoMethod(const std::string& name, const std::string& what = "--method");

// Milliseconds spent per stage of one Track() call. The OpenCV methods fill features_ms (their frame
// preparation: pyramids, normals), icp_ms (the alignment) and total_ms.
struct VoStageTimes {
  double features_ms = 0;  // grey image, corners, 3-D points with covariance
  double index_ms = 0;     // the model's kd-tree
  double track_ms = 0;     // corners tracked from the last good frame, the motion guess from them
  double icp_ms = 0;       // alignment
  double update_ms = 0;    // Kalman updates, insertions, eviction
  double total_ms = 0;     // the whole call, checks included
};

struct VoResult {
  std::chrono::nanoseconds time{0};
  VoStatus status = VoStatus::kLost;
  std::string reason;  // lost: why, e.g. "too few features: 4 < 30"; ok: empty or a restart note
  // ok: the estimate; lost: the last good pose.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  // Covariance of a small perturbation [dp (m); d_theta (rad)], both on world axes, of the camera's
  // centre c and orientation R: c = c + dp, R = exp(d_theta) R. For ours it is the alignment's uncertainty against the
  // model (inflated by the residuals when they exceed the noise model); the OpenCV methods give none, so
  // theirs is a fixed 1 cm / 1 degree per frame diagonal. Lost frames carry 1e6 on the diagonal.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e6;
  // Tracking restarted on this frame after a loss (ours only): a fresh model at a predicted pose,
  // status ok, reason "restarted after N lost frames", covariance inflated by the gap's motion.
  bool restarted = false;
  bool stationary = false;  // zero velocity detected: the pose was held (ours only)
  // Too few features with depth (a wall nearer than the sensor reads): the pose comes from corners
  // tracked in the RGB image since the last frame with features, by PnP; the model is not touched.
  // Status ok, reason says so (ours only).
  bool tracked_only = false;
  int features = 0;         // features with valid depth this frame (ours only)
  int correspondences = 0;  // matched to the model in the final ICP iteration (ours only)
  int model_size = 0;       // model features after the update (ours only)
  int inserted = 0;         // new model features this frame (ours only)
  VoStageTimes ms;
};

// Limits on what a person carrying the camera can do between two frames; shared by every method.
struct MotionLimits {
  double max_speed_mps = 2.5;         // brisk walking is 1.5-2 m/s; running is out of scope
  double max_turn_rate_rad_s = 4.0;   // ~230 deg/s: a fast turn on the spot of the waist or head
  // What any frame may move on top of that: depth noise plus a 1/30 s frame period's jitter.
  double translation_floor_m = 0.05;
  double rotation_floor_rad = 0.10;
  // Longer gaps between frames (dropped frames, a stall) are judged as this long: beyond it the
  // accumulated uncertainty makes a bound meaningless.
  double max_gap_s = 1.0;
  void Validate() const;  // throws wf::InputError naming the field, e.g. "vo.max_speed_mps = 0: ..."
  // Empty when the motion from `T_a` to `T_b` over `dt_s` is possible, else why not.
  std::string Check(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b, double dt_s) const;
};

class VisualOdometry {
 public:
  virtual ~VisualOdometry() = default;

  // Forgets everything and starts again: the next tracked frame is at `T_world_camera`.
  void Reset(const Eigen::Isometry3d& T_world_camera);
  // The pose at `frame`. Throws wf::InputError when the frame is malformed (rgb not CV_8UC3, depth not
  // CV_32FC1, sizes that differ from the intrinsics, invalid intrinsics, a timestamp before the
  // previous frame's). Not thread-safe.
  VoResult Track(const sensors::RgbdFrame& frame);
  virtual VoMethod method() const = 0;

 protected:
  // The world pose of the first frame, as Reset() set it (identity until then).
  const Eigen::Isometry3d& start_pose() const { return start_; }

 private:
  virtual void DoReset() = 0;
  // Called only with a checked frame; fills everything but ms.total_ms and time.
  virtual VoResult DoTrack(const sensors::RgbdFrame& frame) = 0;

  Eigen::Isometry3d start_ = Eigen::Isometry3d::Identity();
  bool have_time_ = false;
  sensors::Timestamp last_time_{0};
};

// The method's default options (feature_vo.h, opencv_vo.h). Throws wf::InputError for invalid options.
std::unique_ptr<VisualOdometry> CreateVisualOdometry(VoMethod method);

}  // namespace navstack
