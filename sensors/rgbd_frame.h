// One RGB-D frame: the unit every source hands to the navigation stack.
#pragma once

#include <chrono>
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sensors/camera_intrinsics.h"

namespace sensors {

// Time since the source's own epoch (a log's first stamp, the simulation's start, the device's boot).
using Timestamp = std::chrono::nanoseconds;

struct RgbdFrame {
  Timestamp timestamp{0};  // when the RGB image was exposed
  // When the depth image was measured, when the source knows it differs from `timestamp` (a TUM
  // log pairs RGB and depth images up to 20 ms apart; a Kinect v1 streams them unsynchronised).
  std::optional<Timestamp> depth_timestamp;
  // CV_8UC3, channel order R, G, B (not OpenCV's usual BGR), intrinsics.height x intrinsics.width.
  cv::Mat rgb;
  // CV_32FC1, z depth in metres, 0 = no reading. Registered to the RGB image (same intrinsics).
  cv::Mat depth_m;
  CameraIntrinsics intrinsics;
  // Camera pose in the world (OpenCV camera frame: x right, y down, z forward) when the source knows it:
  // the simulator does, a recorded log with ground truth does, a live Kinect does not.
  std::optional<Eigen::Isometry3d> T_world_camera;
};

}  // namespace sensors
