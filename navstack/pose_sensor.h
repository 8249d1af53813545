// A sensor that reports the walker's pose directly: the simulator's ground truth (sim/sim_pose_sensor.h)
// or, on the rig, an external tracker. Localisation mode "oracle" (localization.h) reads it.
//
// Frames: world x, y horizontal, z up; heading counter-clockwise from +x. The waist camera pose is an
// OpenCV camera frame (x right, y down, z forward) in the world.
#pragma once

#include <chrono>
#include <string>

#include <Eigen/Geometry>

namespace navstack {

struct PoseReading {
  std::chrono::nanoseconds time{0};
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  Eigen::Isometry3d T_world_waist_camera = Eigen::Isometry3d::Identity();
};

class PoseSensor {
 public:
  virtual ~PoseSensor() = default;
  // The pose now. Not thread-safe.
  virtual PoseReading Read() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace navstack
