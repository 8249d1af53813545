// ATE and RPE on synthetic trajectories with known errors, and the shared fr1/xyz estimates.
#include "scenarios/trajectory_eval.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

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
  // Pairs near the end have j closer than 1 s (TUM's definition takes the closest stamp).
  EXPECT_NEAR(r.rpe_trans_m.median, 0.05, 1e-6);
  EXPECT_NEAR(r.rpe_trans_m.max, 0.05, 1e-6);
  EXPECT_NEAR(r.rpe_rot_deg.max, 0.0, 1e-6);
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
  EXPECT_TRUE(std::filesystem::exists(dir / "r.json"));
  std::ofstream(dir / "bad.txt") << "1.0 2 3\n";
  const auto bad = wftest::RunWayfinder(
      {"eval", "traj", "--gt", (dir / "bad.txt").string(), "--est", (dir / "est.txt").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.txt:1"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace scenarios
