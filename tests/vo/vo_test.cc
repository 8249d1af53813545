// Visual odometry on the real TUM fr1/xyz subset and on frames made by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/localization/feature_vo.h"
#include "navstack/localization/opencv_vo.h"
#include "navstack/localization/vo_localizer.h"
#include "navstack/localization/vo_run.h"
#include "scenarios/trajectory_eval.h"
#include "sensors/tum_log.h"
#include "tests/support/test_support.h"

namespace navstack {
namespace {

constexpr VoMethod kAll[] = {VoMethod::kWayfinder, VoMethod::kOpenCvRgbd, VoMethod::kOpenCvIcp,
                             VoMethod::kOpenCvRgbdIcp};

struct TumOutcome {
  VoSummary summary;
  scenarios::TrajectoryEvalResult eval;
};

TumOutcome RunTum(VoMethod method) {
  sensors::TumSource source(wftest::SharedDataDir() / "tum_fr1_xyz");
  auto vo = CreateVisualOdometry(method);
  const VoRun run = RunVisualOdometry(source, *vo);
  TumOutcome out;
  out.summary = Summarize(run.results);
  out.eval = scenarios::EvaluateTrajectory(source.groundtruth(), run.estimate);
  return out;
}

// The issue's target on real Kinect data: ATE RMSE at most 1.5 cm over the 32 associated frames, none
// lost. Measured: ours 7.6 mm; OpenCV rgbd 7.0, icp 5.4, rgbd-icp 6.5 mm (see the closing note).
TEST(VoTum, Fr1XyzEndToEndWithinTheIssuesAte) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const TumOutcome ours = RunTum(VoMethod::kWayfinder);
  EXPECT_EQ(ours.summary.frames, 32);
  EXPECT_EQ(ours.summary.lost, 0);
  EXPECT_EQ(ours.eval.matched, 32u);
  EXPECT_LE(ours.eval.ate_m.rmse, 0.015);
  // The camera moves ~0.3 m over the subset: a method that stood still would be off by > 5 cm.
  EXPECT_GT(ours.eval.ate_m.rmse, 0.0);
}

TEST(VoTum, EveryOpenCvPeerTracksTheSameFrames) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const TumOutcome ours = RunTum(VoMethod::kWayfinder);
  for (VoMethod m : {VoMethod::kOpenCvRgbd, VoMethod::kOpenCvIcp, VoMethod::kOpenCvRgbdIcp}) {
    const TumOutcome peer = RunTum(m);
    EXPECT_EQ(peer.summary.frames, 32) << ToString(m);
    EXPECT_EQ(peer.summary.lost, 0) << ToString(m);
    EXPECT_LE(peer.eval.ate_m.rmse, 0.02) << ToString(m);
    // Ours stays within 2x of every peer (it is not yet ahead of opencv-icp on this subset).
    EXPECT_LE(ours.eval.ate_m.rmse, 2.0 * peer.eval.ate_m.rmse) << ToString(m);
  }
}

TEST(VoTum, WayfinderVoCommandWritesTheTrajectoryAndStats) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const auto dir = wftest::FreshTempDir("vo_cli");
  const auto est = dir / "est.txt", stats = dir / "stats.json";
  const auto r = wftest::RunWayfinder({"vo", "--source",
                                       "tum:" + (wftest::SharedDataDir() / "tum_fr1_xyz").string(),
                                       "--out", est.string(), "--stats", stats.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("32 frames, 32 ok, 0 lost"), std::string::npos) << r.out;
  EXPECT_EQ(sensors::ReadTumTrajectory(est).size(), 32u);
  const std::string j = wftest::ReadFile(stats);
  EXPECT_NE(j.find("\"lost_frames\": []"), std::string::npos) << j;
  EXPECT_NE(j.find("\"restarted_frames\": []"), std::string::npos) << j;
  const auto e = wftest::RunWayfinder({"eval", "traj", "--gt",
                                       (wftest::SharedDataDir() / "tum_fr1_xyz/groundtruth.txt").string(),
                                       "--est", est.string()});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  const auto bad = wftest::RunWayfinder({"vo", "--source", "tum:/nonexistent", "--method", "orb",
                                         "--out", est.string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--method = \"orb\""), std::string::npos) << bad.err;
}

// Frames made by hand: a plane 2 m ahead, textured with random blobs, or blank.
sensors::RgbdFrame PlaneFrame(int i, bool textured, bool depth, unsigned seed = 3) {
  sensors::RgbdFrame f;
  f.intrinsics = sensors::CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  f.timestamp = std::chrono::milliseconds(1000 + 33 * i);
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::RNG rng(seed);
  if (textured) {
    for (int k = 0; k < 600; ++k) {
      cv::rectangle(f.rgb, cv::Rect(rng.uniform(0, 630), rng.uniform(0, 470), rng.uniform(4, 20),
                                    rng.uniform(4, 20)),
                    cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), -1);
    }
  }
  // Sensor noise on the RGB (Kinect: ~2 grey levels), which alone must not make corners.
  cv::Mat noise(480, 640, CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  cv::Mat rgb16;
  f.rgb.convertTo(rgb16, CV_16SC3);
  rgb16 += noise;
  rgb16.convertTo(f.rgb, CV_8UC3);
  f.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(depth ? 2.0f : 0.0f));
  return f;
}

TEST(FeatureVo, BlankWallAndMissingDepthAreLostNotAWildPose) {
  FeatureVo vo;
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = Eigen::Vector3d(1, 2, 1);
  vo.Reset(start);
  const VoResult first = vo.Track(PlaneFrame(0, true, true));
  ASSERT_EQ(first.status, VoStatus::kOk) << first.reason;
  EXPECT_GT(first.features, 100);
  const VoResult same = vo.Track(PlaneFrame(1, true, true));
  ASSERT_EQ(same.status, VoStatus::kOk) << same.reason;
  EXPECT_LT((same.T_world_camera.translation() - start.translation()).norm(), 0.005);
  EXPECT_TRUE(same.stationary);

  const VoResult blank = vo.Track(PlaneFrame(2, false, true));
  EXPECT_EQ(blank.status, VoStatus::kLost);
  EXPECT_NE(blank.reason.find("too few features"), std::string::npos) << blank.reason;
  EXPECT_LT(blank.features, 30);  // noise of 2 grey levels gives no corner
  EXPECT_TRUE(blank.T_world_camera.isApprox(same.T_world_camera));
  EXPECT_GE(blank.covariance(0, 0), 1e6);

  const VoResult no_depth = vo.Track(PlaneFrame(3, true, false));
  EXPECT_EQ(no_depth.status, VoStatus::kLost);
  EXPECT_EQ(no_depth.features, 0);
  EXPECT_TRUE(no_depth.T_world_camera.isApprox(same.T_world_camera));

  // Tracking resumes at the last good pose when the view comes back.
  const VoResult back = vo.Track(PlaneFrame(4, true, true));
  EXPECT_EQ(back.status, VoStatus::kOk) << back.reason;
  EXPECT_LT((back.T_world_camera.translation() - start.translation()).norm(), 0.005);
}

TEST(FeatureVo, ImageNoiseAloneGivesNoCornersButTheGateCanBeOpened) {
  FeatureVoOptions open;
  open.min_corner_snr = 0;
  FeatureVo gated, ungated(open);
  gated.Reset(Eigen::Isometry3d::Identity());
  ungated.Reset(Eigen::Isometry3d::Identity());
  EXPECT_LT(gated.Track(PlaneFrame(0, false, true)).features, 30);
  EXPECT_GT(ungated.Track(PlaneFrame(0, false, true)).features, 100);  // goodFeaturesToTrack alone
}

TEST(VisualOdometry, MalformedFramesAreInputErrors) {
  for (VoMethod m : kAll) {
    auto vo = CreateVisualOdometry(m);
    vo->Reset(Eigen::Isometry3d::Identity());
    sensors::RgbdFrame f = PlaneFrame(5, true, true);
    EXPECT_EQ(vo->Track(f).status, VoStatus::kOk) << ToString(m);
    sensors::RgbdFrame earlier = PlaneFrame(1, true, true);
    EXPECT_THROW(vo->Track(earlier), wf::InputError) << ToString(m);
    sensors::RgbdFrame bad = PlaneFrame(6, true, true);
    bad.depth_m.convertTo(bad.depth_m, CV_16UC1);
    EXPECT_THROW(vo->Track(bad), wf::InputError) << ToString(m);
    bad = PlaneFrame(7, true, true);
    bad.intrinsics.width = 320;
    EXPECT_THROW(vo->Track(bad), wf::InputError) << ToString(m);
  }
}

TEST(VisualOdometry, MethodsAndOptionsAreChecked) {
  for (VoMethod m : kAll) EXPECT_EQ(ParseVoMethod(ToString(m)), m);
  try {
    ParseVoMethod("orb");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--method = \"orb\": expected wayfinder, opencv-rgbd, opencv-icp or opencv-rgbd-icp");
  }
  FeatureVoOptions o;
  o.max_features = 0;
  try {
    o.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "vo.max_features = 0: must be in [10, 5000]");
  }
  o = {};
  o.limits.max_speed_mps = -1;
  EXPECT_THROW(FeatureVo{o}, wf::InputError);
  OpenCvVoOptions c;
  c.method = VoMethod::kWayfinder;
  EXPECT_THROW(c.Validate(), wf::InputError);
}

TEST(MotionLimits, AWalkerCannotJump) {
  const MotionLimits limits;
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = a;
  b.translation().x() = 0.08;  // 2.4 m/s for one frame at 30 Hz: fine
  EXPECT_EQ(limits.Check(a, b, 1.0 / 30), "");
  b.translation().x() = 0.5;   // 15 m/s
  EXPECT_NE(limits.Check(a, b, 1.0 / 30).find("implausible jump: moved 0.500 m"), std::string::npos);
  EXPECT_EQ(limits.Check(a, b, 0.5), "");  // half a second later it is a walk
  b = a;
  b.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).matrix();  // 34 deg in a frame
  EXPECT_NE(limits.Check(a, b, 1.0 / 30).find("turned 34.4 deg"), std::string::npos);
  // A gap of a minute is judged as max_gap_s: no teleporting through a stall.
  b = a;
  b.translation().x() = 10;
  EXPECT_NE(limits.Check(a, b, 60).find("implausible"), std::string::npos);
}

TEST(VoLocalizer, StartsAtTheFirstFramesPoseAndReportsLost) {
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();  // z forward: -y
  start.translation() = Eigen::Vector3d(3, 4, 1);
  VoLocalizer loc(CreateVisualOdometry(VoMethod::kWayfinder));
  EXPECT_EQ(loc.mode(), "vo");
  sensors::RgbdFrame f = PlaneFrame(0, true, true);
  f.T_world_camera = start;
  PoseEstimate e = loc.Update(f);
  EXPECT_TRUE(e.valid);
  EXPECT_TRUE(e.position_m.isApprox(Eigen::Vector2d(3, 4)));
  EXPECT_NEAR(e.heading_rad, std::atan2(start.linear()(1, 2), start.linear()(0, 2)), 1e-12);
  // Later frames' own poses are never read.
  sensors::RgbdFrame g = PlaneFrame(1, false, true);
  g.T_world_camera = Eigen::Isometry3d::Identity();
  e = loc.Update(g);
  EXPECT_FALSE(e.valid);
  EXPECT_TRUE(e.position_m.isApprox(Eigen::Vector2d(3, 4)));
  EXPECT_EQ(loc.last_result().status, VoStatus::kLost);
  VoLocalizer no_start(CreateVisualOdometry(VoMethod::kWayfinder));
  EXPECT_THROW(no_start.Update(PlaneFrame(0, true, true)), wf::InputError);
}

}  // namespace
}  // namespace navstack
