// ATE and RPE on synthetic trajectories with known errors, and the shared fr1/xyz estimates.
#include "scenarios/trajectory_eval.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "sensors/trajectory.h"
#include "tests/support/test_support.h"

namespace scenarios {
namespace {

sensors::Trajectory Circle(int n, double rate_hz) {
  sensors::Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = i / rate_hz;
    sensors::StampedPose p;
    p.t = sensors::Timestamp(static_cast<int64_t>(1e9 * (100.0 + s)));
    p.T_world_camera.linear() = Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ()).matrix();
    p.T_world_camera.translation() = Eigen::Vector3d(2 * std::cos(0.3 * s), 2 * std::sin(0.3 * s),
                                                     0.2 * std::sin(s));
    t.push_back(p);
  }
  return t;
}

TEST(TrajectoryEval, RigidOffsetIsAlignedAway) {
  const auto gt = Circle(300, 30);
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  offset.translation() = Eigen::Vector3d(5, -3, 1);
  sensors::Trajectory est = gt;
  for (auto& p : est) p.T_world_camera = offset * p.T_world_camera;
  const auto r = EvaluateTrajectory(gt, est);
  EXPECT_EQ(r.matched, 300u);
  EXPECT_LT(r.ate_m.rmse, 1e-9);
  EXPECT_LT(r.rpe_trans_m.rmse, 1e-9);
  EXPECT_TRUE((r.T_gt_est * offset).isApprox(Eigen::Isometry3d::Identity(), 1e-9));
}

TEST(TrajectoryEval, IsotropicPositionNoiseGivesKnownAte) {
  const auto gt = Circle(3000, 30);
  std::mt19937 rng(2);
  const double sigma = 0.01;
  std::normal_distribution<double> n(0, sigma);
  sensors::Trajectory est = gt;
  for (auto& p : est) p.T_world_camera.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
  const auto r = EvaluateTrajectory(gt, est);
  // |e| of a 3-D isotropic Gaussian: RMSE = sigma sqrt(3), mean = sigma * 2 sqrt(2/pi).
  EXPECT_NEAR(r.ate_m.rmse, sigma * std::sqrt(3.0), 0.03 * sigma * std::sqrt(3.0));
  EXPECT_NEAR(r.ate_m.mean, sigma * 2 * std::sqrt(2 / M_PI), 0.03 * sigma * 1.6);
  // RPE over 1 s: difference of two independent errors, RMSE = sigma sqrt(6).
  EXPECT_NEAR(r.rpe_trans_m.rmse, sigma * std::sqrt(6.0), 0.05 * sigma * std::sqrt(6.0));
  EXPECT_NEAR(r.rpe_rot_deg.max, 0.0, 1e-9);
}

TEST(TrajectoryEval, ConstantDriftGivesKnownRpe) {
  // Estimate drifts 5 cm per second along world x: (E_i^-1 E_j)^-1 G_i^-1 G_j = G_j^-1 T(-0.05 dt) G_j,
  // a pure translation of 5 cm for pairs 1 s apart.
  auto gt = Circle(600, 30);
  sensors::Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();
    drift.translation() = Eigen::Vector3d(0.05 * i / 30.0, 0, 0);
    est[i].T_world_camera = drift * gt[i].T_world_camera;
  }
  TrajectoryEvalOptions o;
  o.delta_s = 1.0;
  const auto r = EvaluateTrajectory(gt, est, o);
  // Every pair is 1 s apart (no shorter pairs at the end of the log), so every error is 5 cm.
  EXPECT_EQ(r.rpe_trans_m.count, 570u);
  EXPECT_NEAR(r.rpe_trans_m.min, 0.05, 1e-6);
  EXPECT_NEAR(r.rpe_trans_m.median, 0.05, 1e-6);
  EXPECT_NEAR(r.rpe_trans_m.max, 0.05, 1e-6);
  EXPECT_NEAR(r.rpe_rot_deg.max, 0.0, 1e-6);
}

// 200 poses at 30 Hz span 6.63 s: pose i has a partner exactly delta later only while i + 30 delta <=
// 199. Past that the closest pose is the last one, short of delta by more than the max_dt_s tolerance.
TEST(TrajectoryEval, RpePairsOnlyPosesDeltaApart) {
  const auto gt = Circle(200, 30);
  TrajectoryEvalOptions o;
  o.delta_s = 1.0;
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_trans_m.count, 170u);  // i = 0..169
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_rot_deg.count, 170u);
  o.delta_s = 0.5;
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_trans_m.count, 185u);  // i = 0..184
  // 0.51 s is 15.3 frames: the closest partner is 15 frames (0.01 s) off, within max_dt_s = 0.02 s,
  // and the same 185 poses have one; with a 5 ms tolerance none does.
  o.delta_s = 0.51;
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_trans_m.count, 185u);
  o.max_dt_s = 0.005;
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_trans_m.count, 0u);
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).matched, 200u);
  // A delta longer than the log pairs nothing.
  o = {};
  o.delta_s = 7.0;
  EXPECT_EQ(EvaluateTrajectory(gt, gt, o).rpe_trans_m.count, 0u);
  o.delta_s = 1e9;
  EXPECT_THROW(EvaluateTrajectory(gt, gt, o), wf::InputError);
}

// One range per field; a command names its flag instead of the field (wayfinder eval traj --delta).
TEST(TrajectoryEval, ValidateNamesTheFieldOrTheFlagThatSetIt) {
  auto message = [](const TrajectoryEvalOptions& o, const TrajectoryEvalOptions::FieldNames& names) {
    try {
      o.Validate(names);
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TrajectoryEvalOptions o;
  EXPECT_EQ(message(o, {}), "no error");
  o.delta_s = 1e9;
  EXPECT_EQ(message(o, {}), "eval.delta_s = 1e+09: must be in (0, 86400] seconds");
  EXPECT_EQ(message(o, {{"delta_s", "--delta"}}), "--delta = 1e+09: must be in (0, 86400] seconds (eval.delta_s)");
  o.delta_s = kMaxDeltaS;
  o.max_dt_s = 0;
  EXPECT_EQ(message(o, {{"delta_s", "--delta"}, {"max_dt_s", "--max-dt"}}),
            "--max-dt = 0: must be in (0, 1] seconds (eval.max_dt_s)");
  o.max_dt_s = 1;
  o.rpe_max_dt_s = 1.5;
  EXPECT_EQ(message(o, {{"max_dt_s", "--max-dt"}}), "eval.rpe_max_dt_s = 1.5: must be in (0, 1] seconds");
}

TEST(TrajectoryEval, TooFewMatchesIsAnInputError) {
  auto gt = Circle(10, 30);
  auto est = gt;
  for (auto& p : est) p.t += std::chrono::seconds(100);
  EXPECT_THROW(EvaluateTrajectory(gt, est), wf::InputError);
}

TEST(TrajectoryEval, SharedRgbdSlamEstimateOnFr1Xyz) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz/estimates_from_evo");
  const auto dir = wftest::SharedDataDir() / "tum_fr1_xyz";
  const auto gt = sensors::ReadTumTrajectory(dir / "groundtruth.txt");
  const auto est =
      sensors::ReadTumTrajectory(dir / "estimates_from_evo/freiburg1_xyz-rgbdslam.txt");
  const auto r = EvaluateTrajectory(gt, est);
  EXPECT_GT(r.matched, 700u);
  // Published RGB-D SLAM ATE RMSE on fr1/xyz is about 1.4 cm; a wrong alignment gives decimetres.
  EXPECT_GT(r.ate_m.rmse, 0.005);
  EXPECT_LT(r.ate_m.rmse, 0.03);
}

TEST(TrajectoryEval, CliPrintsTableAndWritesJson) {
  const auto dir = wftest::FreshTempDir("eval_cli");
  const auto gt = Circle(200, 30);
  sensors::WriteTumTrajectory(dir / "gt.txt", gt);
  sensors::WriteTumTrajectory(dir / "est.txt", gt);
  const auto res = wftest::RunWayfinder({"eval", "traj", "--gt", (dir / "gt.txt").string(), "--est",
                                         (dir / "est.txt").string(), "--out",
                                         (dir / "r.json").string()});
  EXPECT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find("ATE (m)"), std::string::npos);
  ASSERT_TRUE(std::filesystem::exists(dir / "r.json"));
  std::ifstream json_in(dir / "r.json");
  const nlohmann::json j = nlohmann::json::parse(json_in);
  EXPECT_EQ(j["matched"], 200);
  EXPECT_EQ(j["rpe_trans_m"]["count"], 170);  // 6.63 s at 30 Hz, delta 1 s: (6.63 - 1) * 30 + 1 pairs
  // Non-finite numbers are bad input naming the file and line.
  for (const char* line : {"100.5 nan 0 0 0 0 0 1", "100.5 0 inf 0 0 0 0 1", "100.5 0 0 1e999 0 0 0 1",
                           "100.5 0 0 0 0 0 0 -nan", "nan 0 0 0 0 0 0 1"}) {
    std::ofstream(dir / "nonfinite.txt") << "# timestamp tx ty tz qx qy qz qw\n100.4 0 0 0 0 0 0 1\n" << line << "\n";
    const auto r = wftest::RunWayfinder(
        {"eval", "traj", "--gt", (dir / "gt.txt").string(), "--est", (dir / "nonfinite.txt").string()});
    EXPECT_EQ(r.exit_code, 2) << line;
    EXPECT_EQ(r.err.rfind("wayfinder: " + (dir / "nonfinite.txt").string() + ":3: ", 0), 0u) << line << ": " << r.err;
  }
  for (const char* delta : {"nan", "inf", "0", "-1", "1e9"}) {
    const auto r = wftest::RunWayfinder({"eval", "traj", "--gt", (dir / "gt.txt").string(), "--est",
                                         (dir / "est.txt").string(), "--delta", delta});
    EXPECT_EQ(r.exit_code, 2) << delta;
    EXPECT_NE(r.err.find("delta_s"), std::string::npos) << delta << ": " << r.err;
  }
  std::ofstream(dir / "bad.txt") << "1.0 2 3\n";
  const auto bad = wftest::RunWayfinder(
      {"eval", "traj", "--gt", (dir / "bad.txt").string(), "--est", (dir / "est.txt").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.txt:1"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace scenarios
