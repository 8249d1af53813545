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

  // Depth gone (a wall nearer than the sensor reads) while the image still shows the texture: the
  // corners tracked from the last frame with features give the pose, flagged as such, with a
  // covariance above an aligned frame's.
  const VoResult no_depth = vo.Track(PlaneFrame(3, true, false));
  EXPECT_EQ(no_depth.status, VoStatus::kOk) << no_depth.reason;
  EXPECT_TRUE(no_depth.tracked_only);
  EXPECT_EQ(no_depth.features, 0);
  EXPECT_NE(no_depth.reason.find("tracked corners"), std::string::npos) << no_depth.reason;
  EXPECT_GE(no_depth.correspondences, 15);
  EXPECT_LT((no_depth.T_world_camera.translation() - start.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(no_depth.T_world_camera.linear().transpose() * start.linear()).angle(),
            0.005);
  EXPECT_GT(no_depth.covariance.trace(), same.covariance.trace());
  // Neither depth nor texture: lost, the pose held.
  const VoResult nothing = vo.Track(PlaneFrame(4, false, false));
  EXPECT_EQ(nothing.status, VoStatus::kLost);
  EXPECT_EQ(nothing.features, 0);
  EXPECT_TRUE(nothing.T_world_camera.isApprox(no_depth.T_world_camera));

  // Tracking resumes at the last good pose when the view comes back.
  const VoResult back = vo.Track(PlaneFrame(5, true, true));
  EXPECT_EQ(back.status, VoStatus::kOk) << back.reason;
  EXPECT_LT((back.T_world_camera.translation() - start.translation()).norm(), 0.005);
}

// A camera at (x, 0, z) looking along +z at a textured wall z = 3 m (a 2 cm grid of random grey
// cells), seen at time t_s; the depth is that of a camera at (depth_x, 0, depth_z) (the position it
// had when the depth image was taken), or none.
sensors::RgbdFrame WallFrame(double t_s, double x, double z, double depth_x, double depth_z,
                             bool depth = true) {
  static const cv::Mat texture = [] {
    cv::Mat t(400, 400, CV_8U);
    cv::RNG rng(11);
    rng.fill(t, cv::RNG::UNIFORM, 0, 256);
    return t;
  }();
  constexpr double kWall = 3.0, kCell = 0.02;
  sensors::RgbdFrame f;
  f.intrinsics = sensors::CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  const sensors::CameraIntrinsics& k = f.intrinsics;
  f.timestamp = std::chrono::nanoseconds(static_cast<long long>(t_s * 1e9));
  cv::Mat map_x(480, 640, CV_32F), map_y(480, 640, CV_32F);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      // The wall point this pixel sees, in texture cells (nearest: sharp corners).
      map_x.at<float>(v, u) = static_cast<float>((x + (u - k.cx) / k.fx * (kWall - z)) / kCell + 200);
      map_y.at<float>(v, u) = static_cast<float>((v - k.cy) / k.fy * (kWall - z) / kCell + 200);
    }
  }
  cv::Mat grey;
  cv::remap(texture, grey, map_x, map_y, cv::INTER_NEAREST);
  cv::cvtColor(grey, f.rgb, cv::COLOR_GRAY2RGB);
  (void)depth_x;  // a fronto-parallel wall's depth does not depend on x
  f.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(depth ? static_cast<float>(kWall - depth_z) : 0.0f));
  return f;
}

// Walking at 1.2 m/s towards a wall with each depth image taken 20 ms before its RGB image (as TUM
// pairs them): with the depth's time given, the pose is where the RGB image was taken; without
// it, the pose lags (not by the whole 2.4 cm the depth lags: the fit weighs the corners' spread in
// the image, which is on time, above the depth, whose noise at 3 m is 1.3 cm).
TEST(FeatureVo, ADepthImageOlderThanItsRgbImageIsMovedToTheRgbTime) {
  constexpr double kSpeed = 1.2, kOffset = 0.020, kDt = 1.0 / 30;
  for (bool stamped : {true, false}) {
    FeatureVo vo;
    vo.Reset(Eigen::Isometry3d::Identity());
    double worst = 0, sum = 0;
    for (int i = 0; i < 20; ++i) {
      const double t = i * kDt, z = kSpeed * t;
      sensors::RgbdFrame f = WallFrame(t, 0, z, 0, i == 0 ? 0 : kSpeed * (t - kOffset));
      if (stamped && i > 0) {
        f.depth_timestamp = f.timestamp - std::chrono::milliseconds(20);
      }
      const VoResult r = vo.Track(f);
      ASSERT_EQ(r.status, VoStatus::kOk) << i << ": " << r.reason;
      // From the third frame on: the compensation needs a velocity, known after two frames.
      if (i < 3) continue;
      const double err = r.T_world_camera.translation().z() - z;
      worst = std::max(worst, std::abs(err));
      sum += err;
    }
    if (stamped) {
      EXPECT_LT(worst, 0.002);
    } else {
      EXPECT_LT(sum / 17, -0.003);  // behind, where the depth was
    }
  }
}

// Walking sideways past a wall whose depth drops out for six frames (nearer than the sensor
// reads): the corners tracked in the image carry the pose through, and tracking resumes after.
TEST(FeatureVo, CornersTrackedInTheImageCarryThePoseThroughADepthDropout) {
  constexpr double kSpeed = 0.6, kDt = 1.0 / 30;
  FeatureVo vo;
  vo.Reset(Eigen::Isometry3d::Identity());
  int tracked_only = 0;
  for (int i = 0; i < 24; ++i) {
    const double t = i * kDt, x = kSpeed * t;
    const bool depth = i < 8 || i >= 14;
    const VoResult r = vo.Track(WallFrame(t, x, 0, x, 0, depth));
    ASSERT_EQ(r.status, VoStatus::kOk) << i << ": " << r.reason;
    EXPECT_EQ(r.tracked_only, !depth) << i;
    tracked_only += r.tracked_only;
    EXPECT_LT((r.T_world_camera.translation() - Eigen::Vector3d(x, 0, 0)).norm(), 0.01) << i;
  }
  EXPECT_EQ(tracked_only, 6);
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

// The model's index is rebuilt only now and then (see feature_vo.h): over a long run that inserts,
// updates and drops features, every nearest-neighbour answer is still the one a search over the
// whole model at its current points gives (single precision, as FLANN computes it). The subset is
// played back and forth for 400 frames with the model capped at 300 features, so that it drops
// features every frame. Measured: 52038 inserted, 68 kd-tree builds, 95 % of the queries find one.
TEST(FeatureVo, TheLazyIndexAnswersAsASearchOfTheWholeCurrentModel) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  std::vector<sensors::RgbdFrame> frames;
  sensors::TumSource source(wftest::SharedDataDir() / "tum_fr1_xyz");
  while (auto f = source.Next()) frames.push_back(std::move(*f));
  ASSERT_EQ(frames.size(), 32u);
  FeatureVoOptions o;
  o.max_model_features = 300;
  FeatureVo vo(o);
  vo.Reset(Eigen::Isometry3d::Identity());
  constexpr double kGate = 0.15;
  const float gate2 = static_cast<float>(kGate * kGate);
  auto brute_nearest = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3f q = p.cast<float>();
    int best = -1;
    float best_d2 = gate2;
    for (size_t i = 0; i < vo.model_size(); ++i) {
      const Eigen::Vector3f m = vo.model_position(i).cast<float>();
      float d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (q(k) - m(k)) * (q(k) - m(k));
      if (best < 0 ? d2 <= best_d2 : d2 < best_d2) {
        best = static_cast<int>(i);
        best_d2 = d2;
      }
    }
    return best;
  };
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  long queries = 0, found = 0, not_the_source = 0, inserted = 0, ok = 0;
  constexpr long kFrames = 400;
  for (long i = 0; i < kFrames; ++i) {
    const long k = i % 62, j = k < 32 ? k : 62 - k;
    sensors::RgbdFrame f = frames[j];
    const sensors::Timestamp t(1'000'000'000LL + i * 33'333'333LL);
    if (f.depth_timestamp) {
      const sensors::Timestamp offset = *f.depth_timestamp - f.timestamp;
      f.depth_timestamp = k < 32 ? t + offset : t - offset;
    }
    f.timestamp = t;
    const VoResult r = vo.Track(f);
    ok += r.status == VoStatus::kOk;
    inserted += r.inserted;
    // Points near every model feature (most find one, not always their own) and some far off.
    std::vector<Eigen::Vector3d> q;
    for (size_t m = 0; m < vo.model_size(); ++m) {
      q.push_back(vo.model_position(m) + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
    }
    for (int n = 0; n < 20; ++n) q.push_back(Eigen::Vector3d(jitter(rng), jitter(rng), 2 + 10 * jitter(rng)));
    const std::vector<int> nn = vo.NearestModelFeatures(q, kGate);
    ASSERT_EQ(nn.size(), q.size());
    for (size_t n = 0; n < q.size(); ++n) {
      ASSERT_EQ(nn[n], brute_nearest(q[n])) << "frame " << i << ", query " << n;
      ++queries;
      found += nn[n] >= 0;
      not_the_source += n < vo.model_size() && nn[n] != static_cast<int>(n);
    }
  }
  EXPECT_EQ(ok, kFrames);
  EXPECT_EQ(vo.model_size(), 300u);
  // Far more features came and went than the model holds, and the tree was rebuilt only now and then.
  EXPECT_GT(inserted, 20000);
  EXPECT_GT(vo.index_rebuilds(), 5);
  EXPECT_LT(vo.index_rebuilds(), kFrames / 3);
  EXPECT_GT(found, queries / 2);
  EXPECT_GT(not_the_source, queries / 20);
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
