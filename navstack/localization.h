// Where the stack believes the walker is. One interface for every localisation mode: this issue ships
// "oracle" (the pose read from a declared pose sensor, i.e. the simulator's truth); visual odometry and
// floor-plan matching come later behind the same interface. Every output names the mode.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "navstack/pose_sensor.h"
#include "sensors/rgbd_frame.h"

namespace navstack {

struct PoseEstimate {
  std::chrono::nanoseconds time{0};
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // world plane
  double heading_rad = 0.0;                               // counter-clockwise from +x
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  // the frame's camera (waist)
  bool valid = false;
  // How sure the localizer is of the pose, [0, 1]: 1 for the oracle and for odometry that tracks
  // (it has no measure of its drift), 0 while it is lost; plan matching and signs: exp(-position
  // sd / 1 m), lost or not (`valid` says whether this frame was tracked). Guidance stops the walker
  // below GuidanceOptions::min_confidence, and whenever the pose is not valid.
  double confidence = 1.0;
  // (x, y, heading) covariance, world axes, when the localizer has one (plan matching and signs).
  std::optional<Eigen::Matrix3d> covariance;
};

class Localizer {
 public:
  virtual ~Localizer() = default;
  // The estimate at the time of `frame`. Not thread-safe.
  virtual PoseEstimate Update(const sensors::RgbdFrame& frame) = 0;
  // "oracle", later "vo", "plan_match".
  virtual std::string mode() const = 0;
  // Guidance holds the walker (the stop pattern, or a turn on the spot it asked for) from now on, or
  // no longer: a localizer whose uncertainty grows with time while it is lost may take it that the
  // walker stands. The default ignores it.
  virtual void SetWalkerHeld(bool /*held*/) {}
};

// A pose on the floor plane as a 3-D one: rotation about z, height 0.
Eigen::Isometry3d LiftToFloor(const Eigen::Isometry2d& T);

// Reads the pose sensor and returns it as the estimate (zero error by construction). `sensor` must
// outlive the localizer.
class OracleLocalizer : public Localizer {
 public:
  explicit OracleLocalizer(const PoseSensor& sensor) : sensor_(sensor) {}
  PoseEstimate Update(const sensors::RgbdFrame& frame) override;
  std::string mode() const override { return "oracle"; }

 private:
  const PoseSensor& sensor_;
};

// The walker's pose from a localizer that tracks a body-mounted camera (visual odometry tracks the
// waist camera, not the body): T_world_body = T_world_camera * T_body_camera^-1, where T_body_camera
// is the mount (body frame: x forward, y left, z up, origin on the floor under the body's centre;
// camera frame OpenCV's). The estimate's position and heading are the body's on the floor plane;
// T_world_camera is the mount on that floor pose (the body stands upright on the floor: the inner
// estimate's height, pitch and roll drift are dropped, so depth is placed from a level camera at
// its mounted height); time and valid are the inner localizer's.
class MountedCameraLocalizer : public Localizer {
 public:
  // `inner` must not be null.
  MountedCameraLocalizer(std::unique_ptr<Localizer> inner, const Eigen::Isometry3d& T_body_camera);
  PoseEstimate Update(const sensors::RgbdFrame& frame) override;
  std::string mode() const override { return inner_->mode(); }
  void SetWalkerHeld(bool held) override { inner_->SetWalkerHeld(held); }
  Localizer& inner() { return *inner_; }

 private:
  std::unique_ptr<Localizer> inner_;
  Eigen::Isometry3d T_body_camera_;
  Eigen::Isometry3d T_camera_body_;
};

}  // namespace navstack
