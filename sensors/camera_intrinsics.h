// Pinhole camera intrinsics in OpenCV's convention.
//
// Camera frame: x right, y down, z forward (optical axis). Pixel coordinates (u, v) have their origin at
// the centre of the top-left pixel, so for a W x H image with the optical axis through the image
// centre, cx = (W - 1) / 2 and cy = (H - 1) / 2. Depth is the z coordinate in metres (what RGB-D
// sensors report), not the distance along the ray.
#pragma once

#include <istream>
#include <string>

#include <Eigen/Core>

namespace sensors {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 0.0;  // focal lengths, pixels
  double fy = 0.0;
  double cx = 0.0;  // principal point, pixels
  double cy = 0.0;

  // Square pixels and a centred principal point for a vertical field of view `fovy_rad`, the way an
  // OpenGL (and MuJoCo) camera with that fovy renders a width x height viewport.
  static CameraIntrinsics FromVerticalFov(int width, int height, double fovy_rad);

  // Throws wf::InputError naming the field (prefixed by `what`) when a value is out of range:
  // sizes in [1, 16384], focal lengths > 0, finite principal point.
  void Validate(const char* what = "intrinsics") const;

  // Pixel of a point in the camera frame. Precondition: p_camera.z() > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_camera) const;
  // Point in the camera frame seen at pixel (u, v) with depth `depth_m` (z, metres).
  Eigen::Vector3d Unproject(double u, double v, double depth_m) const;

  bool operator==(const CameraIntrinsics&) const = default;
};

// The one-line text form that TUM's intrinsics.txt and a fakenect dump's wayfinder_camera.txt share:
// the first line that is not blank or a `#` comment is `width height fx fy cx cy`, and nothing after it
// is read. Throws wf::InputError naming `source:line` for a malformed line or invalid intrinsics
// (`source:line: intrinsics.fx = 0: ...`), and `source` alone when there is no such line.
CameraIntrinsics ReadIntrinsicsLine(std::istream& in, const std::string& source);

}  // namespace sensors
