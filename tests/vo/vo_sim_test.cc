// Visual odometry on sequences rendered in a generated building (EGL), with the Kinect v1 model on:
// a walk down a corridor, a turn on the spot, standing still, and a walk out and back that must
// re-match the model's first features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "navstack/localization/feature_vo.h"
#include "navstack/localization/vo_run.h"
#include "scenarios/trajectory_eval.h"
#include "sensors/kinect_model.h"
#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"
#include "tests/support/test_support.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCameraHeightM = 1.0;     // a waist-mounted Kinect
constexpr double kPitchRad = -15 * kPi / 180;
constexpr double kFovyRad = 43 * kPi / 180; // Kinect v1 colour camera

// A generated building (fixed seed) and its longest corridor centre-line edge.
struct Building {
  sim::MjModelPtr model;
  sim::MjDataPtr data;
  std::unique_ptr<sim::RgbdRenderer> renderer;
  Eigen::Vector2d a, b;  // edge ends, metres
};

Building& TheBuilding() {
  static Building* b = [] {
    auto* out = new Building;
    worlds::PlanGeneratorOptions plan;
    plan.seed = 7;
    plan.layout = "double";
    plan.rooms = 14;
    const worlds::PlanTruth truth = worlds::GeneratePlan(plan).truth;
    worlds::MjcfOptions mjcf;
    mjcf.texture_px = 256;
    const auto written = worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(truth),
                                                wftest::FreshTempDir("vo_building"), mjcf);
    out->model = sim::LoadModelFromFile(written.world_xml);
    out->data = sim::MakeData(*out->model);
    mj_forward(out->model.get(), out->data.get());
    sim::EglOptions egl;
    egl.log_choice = false;
    out->renderer = sim::RgbdRenderer::Create(*out->model, sim::RenderOptions{}, egl);
    // The centre line of the corridor with the longest bounding box side (corridors of the
    // generated layouts are axis-aligned rectangles), 1 m in from each end.
    double best = 0;
    for (const auto& polygon : truth.corridors) {
      Eigen::AlignedBox2d box;
      for (const Eigen::Vector2d& px : polygon) box.extend(truth.PixelToWorld(px));
      const Eigen::Vector2d size = box.sizes(), c = box.center();
      const int axis = size.x() >= size.y() ? 0 : 1;
      if (size[axis] <= best) continue;
      best = size[axis];
      out->a = c;
      out->b = c;
      out->a[axis] = box.min()[axis] + 1.0;
      out->b[axis] = box.max()[axis] - 1.0;
    }
    return out;
  }();
  return *b;
}

struct PathPoint {
  Eigen::Vector2d xy;
  double yaw_rad;
};

// Renders the path (one point per frame at `rate_hz`) through the Kinect model and runs our VO on it.
struct SimRun {
  VoRun run;
  scenarios::TrajectoryEvalResult eval;
  double path_length_m = 0;
};
SimRun RunPath(const std::vector<PathPoint>& path, double rate_hz, FeatureVo& vo,
               const std::function<void(long, const VoResult&)>& each = nullptr,
               const std::function<void(long, sensors::RgbdFrame&)>& alter = nullptr) {
  Building& b = TheBuilding();
  sensors::KinectModelOptions ko;
  ko.timestamp_jitter_s = 0;
  sensors::KinectModel kinect(ko);
  std::mt19937 rng(11);
  SimRun out;
  sensors::RgbdFrame clean;
  Eigen::Isometry3d last_T = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < path.size(); ++i) {
    const Eigen::Isometry3d T = sim::CameraPoseFromYawPitch(
        Eigen::Vector3d(path[i].xy.x(), path[i].xy.y(), kCameraHeightM), path[i].yaw_rad, kPitchRad);
    // A pose held still is rendered once; the Kinect model's noise is fresh every frame.
    if (i == 0 || !T.isApprox(last_T, 1e-12)) clean = b.renderer->RenderPose(*b.data, T, kFovyRad);
    last_T = T;
    sensors::RgbdFrame f = clean;
    f.rgb = clean.rgb.clone();
    f.depth_m = clean.depth_m.clone();
    f.timestamp = std::chrono::nanoseconds(static_cast<int64_t>(1e9 + i * 1e9 / rate_hz));
    kinect.Apply(f, rng);
    if (alter) alter(static_cast<long>(i), f);
    if (i == 0) vo.Reset(T);
    VoResult r = vo.Track(f);
    if (each) each(static_cast<long>(i), r);
    if (r.status == VoStatus::kOk) out.run.estimate.push_back({f.timestamp, r.T_world_camera});
    out.run.truth.push_back({f.timestamp, T});
    if (i > 0) out.path_length_m += (path[i].xy - path[i - 1].xy).norm();
    out.run.results.push_back(std::move(r));
  }
  out.eval = scenarios::EvaluateTrajectory(out.run.truth, out.run.estimate);
  return out;
}

// The first lost frames and their reasons, for failure messages.
std::string LostFrames(const VoRun& run) {
  std::string out;
  int shown = 0;
  for (size_t i = 0; i < run.results.size() && shown < 5; ++i) {
    if (run.results[i].status == VoStatus::kLost) {
      out += " #" + std::to_string(i) + ": " + run.results[i].reason + ";";
      ++shown;
    }
  }
  return out;
}

double Yaw(const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); }

// A walk at 1.2 m/s along `from` -> `to` with the gait's sway: 2 cm sideways and 2 degrees of yaw
// at the 1 Hz stride frequency.
void Walk(std::vector<PathPoint>* path, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
          double rate_hz) {
  const Eigen::Vector2d d = (to - from).normalized(), side(-d.y(), d.x());
  const int n = static_cast<int>(std::round((to - from).norm() / 1.2 * rate_hz));
  for (int i = 0; i < n; ++i) {
    const double t = i / rate_hz, s = 2 * kPi * t;
    path->push_back({from + (to - from) * (double(i) / n) + side * 0.02 * std::sin(s),
                     Yaw(d) + 2 * kPi / 180 * std::sin(s + 0.5)});
  }
}
// A turn on the spot at `rate_rad_s` on average; smooth (the yaw follows a smoothstep, so the turn
// rate ramps up and down as a person's does) unless `abrupt`.
void Turn(std::vector<PathPoint>* path, const Eigen::Vector2d& at, double yaw0, double yaw1,
          double rate_rad_s, double rate_hz, bool abrupt = false) {
  const int n = static_cast<int>(std::round(std::abs(yaw1 - yaw0) / rate_rad_s * rate_hz));
  for (int i = 0; i < n; ++i) {
    const double s = double(i) / n;
    path->push_back({at, yaw0 + (yaw1 - yaw0) * (abrupt ? s : s * s * (3 - 2 * s))});
  }
}

// 6 m down the corridor at 30 Hz. Bound: the issue's drift target, 1 % of the distance walked, for
// the whole path's ATE (6 cm); none lost.
TEST(VoSim, CorridorWalkStaysWithinOnePercentOfTheDistance) {
  Building& b = TheBuilding();
  ASSERT_GT((b.b - b.a).norm(), 7.0);
  const Eigen::Vector2d d = (b.b - b.a).normalized();
  std::vector<PathPoint> path;
  Walk(&path, b.a + 0.5 * d, b.a + 6.5 * d, 30);
  FeatureVo vo;
  const SimRun r = RunPath(path, 30, vo);
  const VoSummary s = Summarize(r.run.results);
  EXPECT_EQ(s.lost, 0) << LostFrames(r.run);
  EXPECT_EQ(s.stationary, 0);  // a walker is never still
  EXPECT_LT(r.eval.ate_m.rmse, 0.01 * r.path_length_m) << r.eval.ate_m.rmse;
  std::printf("corridor walk: %.2f m, ATE RMSE %.4f m\n", r.path_length_m, r.eval.ate_m.rmse);
  const Eigen::Vector3d end_error =
      r.run.estimate.back().T_world_camera.translation() - r.run.truth.back().T_world_camera.translation();
  EXPECT_LT(end_error.norm(), 0.01 * r.path_length_m) << end_error.transpose();
}

// A 120-degree turn on the spot at 30 deg/s, the near wall a metre away. Bound: 2 degrees of yaw at
// the end (per-frame alignment noise of ~0.1 degree over 120 frames grows to ~1 degree) and 5 cm of
// position (the camera turns about its own centre).
TEST(VoSim, TurnOnTheSpot) {
  Building& b = TheBuilding();
  const Eigen::Vector2d d = (b.b - b.a).normalized();
  const Eigen::Vector2d at = b.a + 3.0 * d;
  std::vector<PathPoint> path;
  Turn(&path, at, Yaw(d), Yaw(d) + 2 * kPi / 3, kPi / 6, 30);
  FeatureVo vo;
  const SimRun r = RunPath(path, 30, vo);
  EXPECT_EQ(Summarize(r.run.results).lost, 0) << LostFrames(r.run);
  const Eigen::Isometry3d& est = r.run.estimate.back().T_world_camera;
  const Eigen::Isometry3d& gt = r.run.truth.back().T_world_camera;
  EXPECT_LT(Eigen::AngleAxisd(est.linear().transpose() * gt.linear()).angle() * 180 / kPi, 2.0);
  EXPECT_LT((est.translation() - gt.translation()).norm(), 0.05);
}

// Standing for 10 s (one view, fresh Kinect noise each frame): the issue's bound, under 1 cm of drift;
// zero velocity holds the pose in most frames.
TEST(VoSim, StandingStillForTenSecondsDoesNotDrift) {
  Building& b = TheBuilding();
  const Eigen::Vector2d d = (b.b - b.a).normalized();
  std::vector<PathPoint> path(300, PathPoint{b.a + 2.0 * d, Yaw(d)});
  FeatureVo vo;
  const SimRun r = RunPath(path, 30, vo);
  const VoSummary s = Summarize(r.run.results);
  EXPECT_EQ(s.lost, 0);
  EXPECT_GT(s.stationary, 270);
  double worst = 0;
  for (const auto& p : r.run.estimate) {
    worst = std::max(worst, (p.T_world_camera.translation() - r.run.truth[0].T_world_camera.translation()).norm());
  }
  EXPECT_LT(worst, 0.01);
}

// A full turn on the spot over 20 s at 30 Hz in the corridor, then a second at rest: the start view
// leaves after a sixth of the turn and comes back at its end. More features are inserted than the
// model holds, yet back at the start view the matched model features include ones inserted in the
// first second: the model persists (frame-to-frame odometry, or a model that drops the oldest first,
// would match none of them). The model never exceeds its bound.
TEST(VoSim, BackAtTheStartViewAfterTwentySecondsItReMatchesTheFirstFeatures) {
  Building& b = TheBuilding();
  const Eigen::Vector2d d = (b.b - b.a).normalized();
  const Eigen::Vector2d p0 = b.a + 3.0 * d;
  constexpr double kRate = 30;
  std::vector<PathPoint> path;
  Turn(&path, p0, Yaw(d), Yaw(d) + 2 * kPi, 2 * kPi / 20, kRate);
  for (int i = 0; i < kRate; ++i) path.push_back({p0, Yaw(d)});
  ASSERT_GE(path.size() / kRate, 20.0);
  FeatureVo vo;
  long inserted = 0;
  int max_model = 0, early_matches_at_end = 0;
  const long n = static_cast<long>(path.size());
  const SimRun r = RunPath(path, kRate, vo, [&](long i, const VoResult& res) {
    inserted += res.inserted;
    max_model = std::max(max_model, res.model_size);
    if (i >= n - 5) {
      for (long birth : vo.last_matched_birth_frames()) early_matches_at_end += birth < kRate;
    }
  });
  EXPECT_EQ(Summarize(r.run.results).lost, 0) << LostFrames(r.run);
  EXPECT_GT(inserted, vo.options().max_model_features);
  EXPECT_LE(max_model, vo.options().max_model_features);
  // Measured: ~250 of ~290 matches a frame; half the first second's features are still held.
  EXPECT_GT(early_matches_at_end, 5 * 150) << "over the last 5 frames";
  EXPECT_GT(vo.ModelFeaturesBornBefore(kRate), 200);
  EXPECT_LT(r.eval.ate_m.rmse, 0.05);
  const Eigen::Isometry3d& est = r.run.estimate.back().T_world_camera;
  const Eigen::Isometry3d& gt = r.run.truth.back().T_world_camera;
  // Re-matching the old features closes the loop: measured 0.09 degrees after the full turn.
  EXPECT_LT(Eigen::AngleAxisd(est.linear().transpose() * gt.linear()).angle() * 180 / kPi, 0.5);
}

// The walker brushes an obstacle that fills the view for 1 s (uniform red, nearer than the Kinect
// reads: every frame lost) while walking on at 1.2 m/s, turning by `turn_rad` meanwhile (a
// sidestep). Returns the run, the first ok frame after the block and the restart frame (-1: none).
struct BlockedRun {
  SimRun sim;
  long resumed = -1, restarted = -1;
  double restart_sigma_m = 0, restart_sigma_rad = 0;
  long born_before_restart = -1;
  double blind_m = 0;
  double walked_after_m = 0;  // from the resumed frame to the end
  double worst_after_m = 0;   // position error from the resumed frame on
  double error_at_resume_m = 0;
};
constexpr long kBlockFrom = 60, kBlockTo = 90;  // [from, to) at 30 Hz: 1 s
BlockedRun WalkWithTheViewBlocked(double turn_rad) {
  Building& b = TheBuilding();
  const Eigen::Vector2d d = (b.b - b.a).normalized();
  constexpr double kRate = 30;
  std::vector<PathPoint> path;
  Walk(&path, b.a + 0.5 * d, b.a + 6.5 * d, kRate);
  for (size_t i = kBlockFrom; i < path.size(); ++i) {
    path[i].yaw_rad += turn_rad * std::min(1.0, double(i - kBlockFrom) / (kBlockTo - kBlockFrom));
  }
  FeatureVo vo;
  BlockedRun out;
  out.sim = RunPath(
      path, kRate, vo,
      [&](long i, const VoResult& res) {
        if (i >= kBlockTo && out.resumed < 0 && res.status == VoStatus::kOk) {
          out.resumed = i;
        }
        if (!res.restarted) return;
        EXPECT_EQ(res.status, VoStatus::kOk);
        EXPECT_NE(res.reason.find("restarted after"), std::string::npos) << res.reason;
        if (out.restarted >= 0) return;
        out.restarted = i;
        out.restart_sigma_m = std::sqrt(res.covariance.topLeftCorner<3, 3>().diagonal().minCoeff());
        out.restart_sigma_rad = std::sqrt(res.covariance.bottomRightCorner<3, 3>().diagonal().minCoeff());
        out.born_before_restart = vo.ModelFeaturesBornBefore(i);
      },
      [&](long i, sensors::RgbdFrame& f) {
        if (i < kBlockFrom || i >= kBlockTo) return;
        f.rgb.setTo(cv::Scalar(200, 30, 30));
        f.depth_m.setTo(0.25f);
      });
  for (long i = kBlockFrom; i < kBlockTo && i < long(path.size()); ++i) {
    EXPECT_EQ(out.sim.run.results[i].status, VoStatus::kLost) << "#" << i;
  }
  if (out.resumed < 0) return out;
  out.blind_m = 1.2 * (out.resumed - kBlockFrom + 1) / kRate;
  out.walked_after_m = 1.2 * (long(path.size()) - 1 - out.resumed) / kRate;
  for (size_t i = out.resumed; i < out.sim.run.results.size(); ++i) {
    const double e = (out.sim.run.results[i].T_world_camera.translation() -
                      out.sim.run.truth[i].T_world_camera.translation()).norm();
    if (long(i) == out.resumed) out.error_at_resume_m = e;
    out.worst_after_m = std::max(out.worst_after_m, e);
    EXPECT_EQ(out.sim.run.results[i].status, VoStatus::kOk) << "#" << i << " " << out.sim.run.results[i].reason;
  }
  std::printf("blocked view, turn %.0f deg: resumed #%ld, restarted #%ld, %.2f m blind, error %.3f m at "
              "resume, worst %.3f m after (restart sigma %.2f m %.1f deg)\n",
              turn_rad * 180 / kPi, out.resumed, out.restarted, out.blind_m, out.error_at_resume_m,
              out.worst_after_m, out.restart_sigma_m, out.restart_sigma_rad * 180 / kPi);
  return out;
}

// Walking straight on: the mean recent velocity carried over the gap puts the old model back within
// the correspondence gate, so the very first frame after the block re-matches it (no restart).
// Bound: the prediction's error over 1 s, the gait's 2 cm sway, under a tenth of the 1.2 m walked
// blind (holding the pose would be off by all of it and never re-match: the old code). Measured:
// 1.6 cm at the resumed frame, 94 of 295 features paired.
TEST(VoSim, AfterOneSecondBlindWalkingStraightTheOldModelIsReMatched) {
  const BlockedRun r = WalkWithTheViewBlocked(0.0);
  EXPECT_EQ(r.resumed, kBlockTo) << LostFrames(r.sim.run);
  EXPECT_EQ(r.restarted, -1);
  EXPECT_LT(r.worst_after_m, 0.1 * r.blind_m);
}

// Turning 30 degrees while blind: no prediction lines the old model up, so within
// restart_after_lost_frames frames tracking restarts on a fresh model (the old one dropped) at the
// velocity-moved pose with the heading held. Bounds: the restart frame's covariance covers what a
// walker can do in the gap (at least max_speed x 1 s and max_turn_rate x 1 s as one sigma); the
// error at the restart is below a fifth of the 1.2 m walked blind; afterwards the held heading's
// 30 degree error swings the track by at most sin(30 deg) of the distance walked since (2.4 m), so
// it stays below that plus the blind distance's fifth. Measured: 5 cm at the restart, 1.28 m worst.
TEST(VoSim, AfterOneSecondBlindTurningTrackingRestartsOnAFreshModel) {
  const double turn = 30 * kPi / 180;
  const BlockedRun r = WalkWithTheViewBlocked(turn);
  ASSERT_GE(r.resumed, kBlockTo) << LostFrames(r.sim.run);
  EXPECT_LE(r.resumed, kBlockTo + 3) << LostFrames(r.sim.run);
  EXPECT_EQ(r.restarted, r.resumed);
  EXPECT_EQ(Summarize(r.sim.run.results).restarted, 1);
  EXPECT_EQ(r.born_before_restart, 0);
  const MotionLimits limits;
  EXPECT_GT(r.restart_sigma_m, limits.max_speed_mps * 1.0);
  EXPECT_GT(r.restart_sigma_rad, std::min(limits.max_turn_rate_rad_s * 1.0, kPi - 1e-9));
  EXPECT_LT(r.error_at_resume_m, 0.2 * r.blind_m);
  EXPECT_LT(r.worst_after_m, 0.2 * r.blind_m + std::sin(turn) * r.walked_after_m);
}

}  // namespace
}  // namespace navstack
