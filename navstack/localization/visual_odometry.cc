#include "navstack/localization/visual_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "navstack/localization/feature_vo.h"
#include "navstack/localization/opencv_vo.h"
#include "sensors/trajectory.h"

namespace navstack {

const char* ToString(VoStatus status) { return status == VoStatus::kOk ? "ok" : "lost"; }

const char* ToString(VoMethod method) {
  switch (method) {
    case VoMethod::kWayfinder: return "wayfinder";
    case VoMethod::kOpenCvRgbd: return "opencv-rgbd";
    case VoMethod::kOpenCvIcp: return "opencv-icp";
    case VoMethod::kOpenCvRgbdIcp: return "opencv-rgbd-icp";
  }
  return "?";
}

VoMethod ParseVoMethod(const std::string& name, const std::string& what) {
  for (VoMethod m : {VoMethod::kWayfinder, VoMethod::kOpenCvRgbd, VoMethod::kOpenCvIcp,
                     VoMethod::kOpenCvRgbdIcp}) {
    if (name == ToString(m)) return m;
  }
  throw wf::InputError(what + " = \"" + name +
                       "\": expected wayfinder, opencv-rgbd, opencv-icp or opencv-rgbd-icp");
}

void MotionLimits::Validate() const {
  auto check = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "vo.limits.%s = %g: %s", field, v, rule);
      throw wf::InputError(buf);
    }
  };
  check(max_speed_mps > 0, "max_speed_mps", max_speed_mps, "must be > 0");
  check(max_turn_rate_rad_s > 0, "max_turn_rate_rad_s", max_turn_rate_rad_s, "must be > 0");
  check(translation_floor_m >= 0, "translation_floor_m", translation_floor_m, "must be >= 0");
  check(rotation_floor_rad >= 0, "rotation_floor_rad", rotation_floor_rad, "must be >= 0");
  check(max_gap_s > 0, "max_gap_s", max_gap_s, "must be > 0");
}

std::string MotionLimits::Check(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                double dt_s) const {
  const double dt = std::clamp(dt_s, 0.0, max_gap_s);
  const double moved = (T_b.translation() - T_a.translation()).norm();
  const double turned = Eigen::AngleAxisd(T_a.linear().transpose() * T_b.linear()).angle();
  const double max_moved = translation_floor_m + max_speed_mps * dt;
  const double max_turned = rotation_floor_rad + max_turn_rate_rad_s * dt;
  char buf[160];
  if (moved > max_moved) {
    std::snprintf(buf, sizeof buf, "implausible jump: moved %.3f m in %.3f s (at most %.3f m)", moved,
                  dt_s, max_moved);
    return buf;
  }
  if (turned > max_turned) {
    std::snprintf(buf, sizeof buf, "implausible jump: turned %.1f deg in %.3f s (at most %.1f deg)",
                  turned * 180 / M_PI, dt_s, max_turned * 180 / M_PI);
    return buf;
  }
  return "";
}

void VisualOdometry::Reset(const Eigen::Isometry3d& T_world_camera) {
  start_ = T_world_camera;
  have_time_ = false;
  DoReset();
}

VoResult VisualOdometry::Track(const sensors::RgbdFrame& frame) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string at = "frame " + sensors::FormatTumTimestamp(frame.timestamp) + ": ";
  frame.intrinsics.Validate((at + "intrinsics").c_str());
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  if (frame.rgb.type() != CV_8UC3 || frame.rgb.cols != w || frame.rgb.rows != h) {
    throw wf::InputError(at + "rgb must be CV_8UC3 " + std::to_string(w) + "x" + std::to_string(h));
  }
  if (frame.depth_m.type() != CV_32FC1 || frame.depth_m.cols != w || frame.depth_m.rows != h) {
    throw wf::InputError(at + "depth_m must be CV_32FC1 " + std::to_string(w) + "x" +
                         std::to_string(h));
  }
  if (have_time_ && frame.timestamp < last_time_) {
    throw wf::InputError(at + "timestamp before the previous frame's " +
                         sensors::FormatTumTimestamp(last_time_));
  }
  have_time_ = true;
  last_time_ = frame.timestamp;
  VoResult r = DoTrack(frame);
  r.time = frame.timestamp;
  if (r.status == VoStatus::kLost) r.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e6;
  r.ms.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::unique_ptr<VisualOdometry> CreateVisualOdometry(VoMethod method) {
  if (method == VoMethod::kWayfinder) return std::make_unique<FeatureVo>();
  OpenCvVoOptions o;
  o.method = method;
  return std::make_unique<OpenCvVo>(o);
}

}  // namespace navstack
