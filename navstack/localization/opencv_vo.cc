#include "navstack/localization/opencv_vo.h"

#include <chrono>
#include <cstdio>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace navstack {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

void OpenCvVoOptions::Validate() const {
  auto check = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "vo.opencv.%s = %g: %s", field, v, rule);
      throw wf::InputError(buf);
    }
  };
  if (method == VoMethod::kWayfinder) {
    throw wf::InputError("vo.opencv.method = wayfinder: expected an OpenCV method");
  }
  check(min_depth_m > 0, "min_depth_m", min_depth_m, "must be > 0");
  check(max_depth_m > min_depth_m && max_depth_m <= 20, "max_depth_m", max_depth_m,
        "must be in (min_depth_m, 20]");
  check(max_depth_diff_m > 0, "max_depth_diff_m", max_depth_diff_m, "must be > 0");
  check(max_points_part > 0 && max_points_part <= 1, "max_points_part", max_points_part,
        "must be in (0, 1]");
  limits.Validate();
}

OpenCvVo::OpenCvVo(const OpenCvVoOptions& options) : options_(options) {
  options_.Validate();
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  const float lo = static_cast<float>(options_.min_depth_m);
  const float hi = static_cast<float>(options_.max_depth_m);
  const float diff = static_cast<float>(options_.max_depth_diff_m);
  const float part = static_cast<float>(options_.max_points_part);
  switch (options_.method) {
    case VoMethod::kOpenCvRgbd:
      odometry_ = cv::rgbd::RgbdOdometry::create(k, lo, hi, diff, {}, {}, part);
      break;
    case VoMethod::kOpenCvIcp:
      odometry_ = cv::rgbd::ICPOdometry::create(k, lo, hi, diff, part);
      break;
    default:
      odometry_ = cv::rgbd::RgbdICPOdometry::create(k, lo, hi, diff, part);
      break;
  }
}

void OpenCvVo::DoReset() { reference_.release(); }

VoResult OpenCvVo::DoTrack(const sensors::RgbdFrame& frame) {
  VoResult res;
  const double now_s = frame.timestamp.count() * 1e-9;
  auto t0 = Clock::now();
  if (!have_intrinsics_ || !(intrinsics_ == frame.intrinsics)) {
    const sensors::CameraIntrinsics& k = frame.intrinsics;
    cv::Mat m = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    odometry_->setCameraMatrix(m);
    intrinsics_ = k;
    have_intrinsics_ = true;
    reference_.release();  // its cache was made with the old camera
  }
  cv::Mat grey;
  cv::cvtColor(frame.rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Ptr<cv::rgbd::OdometryFrame> current =
      cv::rgbd::OdometryFrame::create(grey, frame.depth_m.clone());
  odometry_->prepareFrameCache(current, cv::rgbd::OdometryFrame::CACHE_ALL);
  res.ms.features_ms = MsSince(t0);
  if (!reference_) {
    reference_ = current;
    T_reference_ = start_pose();
    t_reference_s_ = now_s;
    res.status = VoStatus::kOk;
    res.T_world_camera = T_reference_;
    res.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-12;
    return res;
  }
  res.T_world_camera = T_reference_;
  t0 = Clock::now();
  cv::Mat rt;
  // compute(src, dst) gives dst_p = Rt src_p: with src the current frame, Rt = T_reference_current.
  const bool ok = odometry_->compute(current, reference_, rt);
  res.ms.icp_ms = MsSince(t0);
  if (!ok || rt.empty()) {
    res.status = VoStatus::kLost;
    res.reason = std::string(ToString(options_.method)) + " found no alignment";
    return res;
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = rt.at<double>(r, c);
  }
  Eigen::Isometry3d T_ref_cur(m);
  const Eigen::Isometry3d T = T_reference_ * T_ref_cur;
  const std::string implausible = options_.limits.Check(T_reference_, T, now_s - t_reference_s_);
  if (!implausible.empty()) {
    res.status = VoStatus::kLost;
    res.reason = implausible;
    return res;
  }
  reference_ = current;
  T_reference_ = T;
  t_reference_s_ = now_s;
  res.status = VoStatus::kOk;
  res.T_world_camera = T;
  Eigen::Matrix<double, 6, 1> d;
  const double rad = M_PI / 180.0;
  d << 1e-4, 1e-4, 1e-4, rad * rad, rad * rad, rad * rad;
  res.covariance = d.asDiagonal();
  return res;
}

}  // namespace navstack
