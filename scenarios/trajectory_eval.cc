#include "scenarios/trajectory_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <Eigen/SVD>

#include "common/error.h"
#include "common/num.h"
#include "sensors/tum_log.h"

namespace scenarios {
namespace {

sensors::Timestamp Seconds(double s) {
  return sensors::Timestamp(static_cast<int64_t>(std::llround(s * 1e9)));
}

size_t ClosestIndex(const sensors::Trajectory& traj, sensors::Timestamp t) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const sensors::StampedPose& p, sensors::Timestamp x) { return p.t < x; });
  if (it == traj.end()) return traj.size() - 1;
  if (it == traj.begin()) return 0;
  const size_t i = static_cast<size_t>(it - traj.begin());
  return (t - traj[i - 1].t) <= (traj[i].t - t) ? i - 1 : i;
}

double AbsSeconds(sensors::Timestamp a, sensors::Timestamp b) {
  return std::abs(static_cast<double>((a - b).count())) * 1e-9;
}

}  // namespace

void TrajectoryEvalOptions::Validate(const FieldNames& names) const {
  // Each value in (0, hi] seconds.
  auto check = [&](const char* field, double value, double hi) {
    if (value > 0 && value <= hi) return;
    const std::string option = std::string("eval.") + field;
    const auto flag = names.find(field);
    throw wf::InputError((flag != names.end() ? flag->second : option) + " = " + wf::Num(value) +
                         ": must be in (0, " + wf::Num(hi) + "] seconds" +
                         (flag != names.end() ? " (" + option + ")" : ""));
  };
  check("max_dt_s", max_dt_s, 1);
  check("delta_s", delta_s, kMaxDeltaS);
  check("rpe_max_dt_s", rpe_max_dt_s, 1);
}

ErrorStats ComputeStats(std::vector<double> values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0, sum2 = 0;
  for (double v : values) {
    sum += v;
    sum2 += v * v;
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  s.std = std::sqrt(std::max(0.0, sum2 / n - s.mean * s.mean));
  s.min = values.front();
  s.max = values.back();
  // numpy.median: the mean of the two middle values for an even count.
  const size_t m = values.size() / 2;
  s.median = values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
  return s;
}

/* Horn's quaternion method and the SVD form (Arun, Umeyama without scale) give the same optimum; the SVD
   form is shorter with Eigen. The sign fix keeps a proper rotation. */
Eigen::Isometry3d HornAlign(const std::vector<Eigen::Vector3d>& est,
                            const std::vector<Eigen::Vector3d>& gt) {
  WF_DEMAND(est.size() == gt.size() && est.size() >= 3);
  Eigen::Vector3d me = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < est.size(); ++i) {
    me += est[i];
    mg += gt[i];
  }
  me /= static_cast<double>(est.size());
  mg /= static_cast<double>(gt.size());
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < est.size(); ++i) W += (gt[i] - mg) * (est[i] - me).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * S * svd.matrixV().transpose();
  T.translation() = mg - T.linear() * me;
  return T;
}

TrajectoryEvalResult EvaluateTrajectory(const sensors::Trajectory& gt, const sensors::Trajectory& est,
                                        const TrajectoryEvalOptions& options) {
  options.Validate();
  TrajectoryEvalResult r;
  r.gt_poses = gt.size();
  r.est_poses = est.size();
  std::vector<sensors::Timestamp> te, tg;
  for (const auto& p : est) te.push_back(p.t);
  for (const auto& p : gt) tg.push_back(p.t);
  const auto pairs = sensors::AssociateTimestamps(te, tg, Seconds(options.max_dt_s));
  r.matched = pairs.size();
  if (pairs.size() < 3) {
    throw wf::InputError("eval: only " + std::to_string(pairs.size()) +
                         " estimate poses have a ground-truth pose within max_dt_s = " +
                         std::to_string(options.max_dt_s) + " s; need >= 3 (do the clocks match?)");
  }
  std::vector<Eigen::Vector3d> pe, pg;
  for (const auto& [i, j] : pairs) {
    pe.push_back(est[i].T_world_camera.translation());
    pg.push_back(gt[j].T_world_camera.translation());
  }
  r.T_gt_est = HornAlign(pe, pg);
  std::vector<double> ate;
  for (size_t k = 0; k < pe.size(); ++k) ate.push_back((r.T_gt_est * pe[k] - pg[k]).norm());
  r.ate_m = ComputeStats(ate);

  std::vector<double> rpe_t, rpe_r;
  const sensors::Timestamp delta = Seconds(options.delta_s);
  const sensors::Timestamp delta_tolerance = Seconds(options.max_dt_s);
  for (size_t i = 0; i < est.size(); ++i) {
    // The pose closest to t_i + delta, kept only when it is within max_dt_s of it: past the end of the
    // log the closest pose is the last one, less than delta after t_i.
    const size_t j = ClosestIndex(est, est[i].t + delta);
    if (j == i || std::chrono::abs(est[j].t - (est[i].t + delta)) > delta_tolerance) continue;
    const size_t gi = ClosestIndex(gt, est[i].t), gj = ClosestIndex(gt, est[j].t);
    if (AbsSeconds(gt[gi].t, est[i].t) + AbsSeconds(gt[gj].t, est[j].t) > options.rpe_max_dt_s) {
      continue;
    }
    const Eigen::Isometry3d de = est[i].T_world_camera.inverse() * est[j].T_world_camera;
    const Eigen::Isometry3d dg = gt[gi].T_world_camera.inverse() * gt[gj].T_world_camera;
    const Eigen::Isometry3d e = de.inverse() * dg;
    rpe_t.push_back(e.translation().norm());
    // atan2 of the skew and symmetric parts: accurate near 0 where acos((trace - 1) / 2) is not.
    const Eigen::Matrix3d R = e.rotation();
    const double sin_part =
        0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
    rpe_r.push_back(std::atan2(sin_part, 0.5 * (R.trace() - 1.0)) * 180.0 / std::numbers::pi);
  }
  r.rpe_trans_m = ComputeStats(rpe_t);
  r.rpe_rot_deg = ComputeStats(rpe_r);
  return r;
}

}  // namespace scenarios
