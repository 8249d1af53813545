#include "sensors/camera_intrinsics.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "common/error.h"

namespace sensors {

CameraIntrinsics CameraIntrinsics::FromVerticalFov(int width, int height, double fovy_rad) {
  if (!(fovy_rad > 0.0 && fovy_rad < std::numbers::pi)) {
    std::ostringstream msg;
    msg << "fovy = " << fovy_rad << " rad: must be in (0, pi)";
    throw wf::InputError(msg.str());
  }
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fovy_rad);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

void CameraIntrinsics::Validate(const char* what) const {
  auto fail = [&](const char* field, double value, const char* expected) {
    std::ostringstream msg;
    msg << what << "." << field << " = " << value << ": " << expected;
    throw wf::InputError(msg.str());
  };
  constexpr int kMaxSide = 16384;
  if (width < 1 || width > kMaxSide) fail("width", width, "must be in [1, 16384]");
  if (height < 1 || height > kMaxSide) fail("height", height, "must be in [1, 16384]");
  if (!(fx > 0.0) || !std::isfinite(fx)) fail("fx", fx, "must be a finite value > 0");
  if (!(fy > 0.0) || !std::isfinite(fy)) fail("fy", fy, "must be a finite value > 0");
  if (!std::isfinite(cx)) fail("cx", cx, "must be finite");
  if (!std::isfinite(cy)) fail("cy", cy, "must be finite");
}

CameraIntrinsics ReadIntrinsicsLine(std::istream& in, const std::string& source) {
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no);
    std::istringstream f(line);
    CameraIntrinsics k;
    std::string extra;
    if (!(f >> k.width >> k.height >> k.fx >> k.fy >> k.cx >> k.cy) || (f >> extra)) {
      throw wf::InputError(where + ": expected `width height fx fy cx cy`");
    }
    k.Validate((where + ": intrinsics").c_str());
    return k;
  }
  throw wf::InputError(source + ": no `width height fx fy cx cy` line");
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& p_camera) const {
  WF_DEMAND(p_camera.z() > 0.0);
  return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
}

Eigen::Vector3d CameraIntrinsics::Unproject(double u, double v, double depth_m) const {
  return {(u - cx) / fx * depth_m, (v - cy) / fy * depth_m, depth_m};
}

}  // namespace sensors
