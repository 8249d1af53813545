// Trajectory error with the TUM RGB-D benchmark's definitions (Sturm et al. 2012; evaluate_ate.py and
// evaluate_rpe.py).
//
// ATE: estimate and ground truth are associated by timestamp (associate.py: pairs closer than
// max_dt_s, best first, each stamp once), the estimate's positions are aligned to the ground truth's with
// Horn's closed-form rigid alignment (rotation and translation, no scale), and the statistics are over the
// residual position errors.
// RPE: for each estimate pose i, j is the estimate pose closest in time to t_i + delta_s, kept only when
// |t_j - t_i - delta_s| <= max_dt_s (the association window: a pair must be delta_s apart to the same
// tolerance as a matched pose; near the end of a log there is no such j, so a log of duration D at rate f
// gives about (D - delta_s) f pairs, not one per pose). Each of i, j is matched to the closest
// ground-truth pose; pairs whose two matches are together more than rpe_max_dt_s off are skipped. The
// error is (E_i^-1 E_j)^-1 (G_i^-1 G_j), its translation norm and rotation angle. evaluate_rpe.py only
// drops j = the last pose, which at 30 Hz keeps pairs up to 1/30 s short of delta_s; max_dt_s (0.02 s
// by default) keeps every pair of a 30 Hz log whose partner exists (the closest stamp is within 1/60 s).
#pragma once

#include <map>
#include <string>

#include <Eigen/Geometry>

#include "sensors/trajectory.h"

namespace scenarios {

constexpr double kMaxDeltaS = 86400.0;  // an RPE delta of more than a day is a typo

struct TrajectoryEvalOptions {
  double max_dt_s = 0.02;      // ATE association and RPE delta tolerance, (0, 1]
  double delta_s = 1.0;        // RPE time delta, (0, kMaxDeltaS]
  double rpe_max_dt_s = 0.01;  // (0, 1]
  // Throws wf::InputError naming the field, e.g. `eval.delta_s = 0: must be in (0, 86400] seconds`. A
  // field that `names` maps (e.g. "delta_s" -> "--delta") is named so instead, the field after it: a
  // command that sets the field from a flag reports `--delta = 0: must be in (0, 86400] seconds
  // (eval.delta_s)`.
  using FieldNames = std::map<std::string, std::string>;
  void Validate(const FieldNames& names = {}) const;
};

struct ErrorStats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};

struct TrajectoryEvalResult {
  size_t gt_poses = 0, est_poses = 0, matched = 0;
  ErrorStats ate_m;
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();  // the alignment found
  ErrorStats rpe_trans_m;
  ErrorStats rpe_rot_deg;
};

ErrorStats ComputeStats(std::vector<double> values);

// Horn (1987) closed form: the rigid transform T minimising sum |gt_i - T est_i|^2. Needs >= 3 points.
Eigen::Isometry3d HornAlign(const std::vector<Eigen::Vector3d>& est,
                            const std::vector<Eigen::Vector3d>& gt);

// Throws wf::InputError when fewer than 3 poses match (naming max_dt_s).
TrajectoryEvalResult EvaluateTrajectory(const sensors::Trajectory& gt, const sensors::Trajectory& est,
                                        const TrajectoryEvalOptions& options = {});

}  // namespace scenarios
