#include "navstack/localization/plan_localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "belt_model/belt_geometry.h"
#include "common/check_option.h"
#include "common/error.h"
#include "common/text.h"
#include "navstack/localization/vo_localizer.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;

void Check(bool ok, const std::string& field, double value, const std::string& expectation) {
  wf::CheckOption(ok, "plan_localizer." + field, value, expectation);
}

double Wrap(double a) { return belt_model::WrapAngle(a); }
double AngleDiffRad(double a, double b) { return std::abs(Wrap(a - b)); }
double AngleOf(const Eigen::Isometry2d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

Eigen::Isometry2d Iso(double x, double y, double theta) {
  Eigen::Isometry2d T = Eigen::Isometry2d::Identity();
  T.linear() = Eigen::Rotation2Dd(theta).toRotationMatrix();
  T.translation() << x, y;
  return T;
}

double MaxSd(const Eigen::Matrix2d& P) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (P + P.transpose()));
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

}  // namespace

void PlanLocalizerOptions::Validate() const {
  Check(keyframe_interval_s > 0 && keyframe_interval_s <= 10, "keyframe_interval_s", keyframe_interval_s,
        "must be in (0, 10]");
  Check(history_frames >= 1 && history_frames <= 100, "history_frames", history_frames, "must be in [1, 100]");
  Check(pixel_stride >= 1 && pixel_stride <= 64, "pixel_stride", pixel_stride, "must be in [1, 64]");
  Check(max_height_m > 0 && max_height_m <= 5, "max_height_m", max_height_m, "must be in (0, 5]");
  Check(min_height_m >= 0 && min_height_m < max_height_m, "min_height_m", min_height_m,
        "must be in [0, max_height_m)");
  Check(max_range_m > 0 && max_range_m <= 20, "max_range_m", max_range_m, "must be in (0, 20]");
  Check(scan_cell_m > 0 && scan_cell_m <= 1, "scan_cell_m", scan_cell_m, "must be in (0, 1]");
  Check(min_scan_points >= 1, "min_scan_points", min_scan_points, "must be at least 1");
  Check(match_interval_s > 0 && match_interval_s <= 60, "match_interval_s", match_interval_s, "must be in (0, 60]");
  Check(window.linear_m >= 0 && window.linear_m <= 20, "window.linear_m", window.linear_m, "must be in [0, 20]");
  Check(window.angular_rad >= 0 && window.angular_rad <= kPi, "window.angular_rad", window.angular_rad,
        "must be in [0, pi]");
  Check(min_score >= 0 && min_score <= 1, "min_score", min_score, "must be in [0, 1]");
  Check(max_ambiguity >= 0 && max_ambiguity <= 1, "max_ambiguity", max_ambiguity, "must be in [0, 1]");
  Check(gate_sd > 0, "gate_sd", gate_sd, "must be positive");
  Check(max_speed_mps > 0, "max_speed_mps", max_speed_mps, "must be positive");
  Check(max_turn_rate_rad_s > 0, "max_turn_rate_rad_s", max_turn_rate_rad_s, "must be positive");
  Check(match_floor_sd_m > 0, "match_floor_sd_m", match_floor_sd_m, "must be positive");
  Check(match_floor_sd_rad > 0, "match_floor_sd_rad", match_floor_sd_rad, "must be positive");
  Check(odometry_drift_per_m >= 0, "odometry_drift_per_m", odometry_drift_per_m, "must be >= 0");
  Check(odometry_drift_rad_per_rad >= 0, "odometry_drift_rad_per_rad", odometry_drift_rad_per_rad, "must be >= 0");
  Check(odometry_drift_rad_per_m >= 0, "odometry_drift_rad_per_m", odometry_drift_rad_per_m, "must be >= 0");
  Check(lost_growth_mps >= 0, "lost_growth_mps", lost_growth_mps, "must be >= 0");
  Check(held_lost_growth_mps >= 0 && held_lost_growth_mps <= lost_growth_mps, "held_lost_growth_mps",
        held_lost_growth_mps, "must be in [0, lost_growth_mps]");
  Check(lost_growth_rad_s >= 0, "lost_growth_rad_s", lost_growth_rad_s, "must be >= 0");
  Check(confidence_scale_m > 0, "confidence_scale_m", confidence_scale_m, "must be positive");
  Check(global_below_confidence >= 0 && global_below_confidence <= 1, "global_below_confidence",
        global_below_confidence, "must be in [0, 1]");
  Check(global_interval_s > 0, "global_interval_s", global_interval_s, "must be positive");
  Check(start_sd_m > 0, "start_sd_m", start_sd_m, "must be positive");
  Check(start_sd_rad > 0 && start_sd_rad <= kPi, "start_sd_rad", start_sd_rad, "must be in (0, pi]");
  Check(global_window_below_sd_m > 0, "global_window_below_sd_m", global_window_below_sd_m, "must be positive");
  Check(partial_max_turn_rad >= 0 && partial_max_turn_rad <= kPi, "partial_max_turn_rad", partial_max_turn_rad,
        "must be in [0, pi]");
  Check(global_max_ambiguity >= 0 && global_max_ambiguity <= 1, "global_max_ambiguity", global_max_ambiguity,
        "must be in [0, 1]");
  Check(sign_ask_within_m > 0 && sign_ask_within_m <= 50, "sign_ask_within_m", sign_ask_within_m,
        "must be in (0, 50]");
  Check(sign_ask_bearing_rad > 0 && sign_ask_bearing_rad <= kPi, "sign_ask_bearing_rad", sign_ask_bearing_rad,
        "must be in (0, pi]");
  Check(sign_min_interval_s > 0, "sign_min_interval_s", sign_min_interval_s, "must be positive");
  Check(sign_min_move_m >= 0, "sign_min_move_m", sign_min_move_m, "must be >= 0");
  Check(sign_min_turn_rad >= 0, "sign_min_turn_rad", sign_min_turn_rad, "must be >= 0");
  Check(sign_lost_interval_s > 0, "sign_lost_interval_s", sign_lost_interval_s, "must be positive");
  Check(sign_max_heading_sd_rad > 0 && sign_max_heading_sd_rad <= kPi, "sign_max_heading_sd_rad",
        sign_max_heading_sd_rad, "must be in (0, pi]");
  Check(sign_circle_headings >= 8 && sign_circle_headings <= 360, "sign_circle_headings", sign_circle_headings,
        "must be in [8, 360]");
  Check(global_modes >= 2 && global_modes <= 16, "global_modes", global_modes, "must be in [2, 16]");
  Check(hypothesis_sd_m > 0, "hypothesis_sd_m", hypothesis_sd_m, "must be positive");
  Check(relocate_chi2 > 0, "relocate_chi2", relocate_chi2, "must be positive");
  Check(relocate_sd_m > 0, "relocate_sd_m", relocate_sd_m, "must be positive");
  Check(relocate_within_s > 0, "relocate_within_s", relocate_within_s, "must be positive");
  Check(hypothesis_sd_rad > 0, "hypothesis_sd_rad", hypothesis_sd_rad, "must be positive");
  Check(hypothesis_max_m > 0, "hypothesis_max_m", hypothesis_max_m, "must be positive");
  grid.Validate();
  matcher.Validate();
}

cv::Mat WallMaskFromPlan(const cv::Mat& plan_image, const std::vector<std::vector<cv::Point2d>>& text_boxes,
                         int dark_below) {
  if (plan_image.empty()) throw wf::InputError("wall mask: the plan image is empty");
  cv::Mat grey;
  if (plan_image.type() == CV_8UC1) {
    grey = plan_image;
  } else if (plan_image.type() == CV_8UC3) {
    cv::cvtColor(plan_image, grey, cv::COLOR_BGR2GRAY);
  } else {
    throw wf::InputError("wall mask: the plan image must be CV_8UC1 or CV_8UC3 (BGR)");
  }
  cv::Mat mask = grey < dark_below;
  for (const std::vector<cv::Point2d>& box : text_boxes) {
    if (box.size() < 3) continue;
    std::vector<cv::Point> poly;
    for (const cv::Point2d& p : box) poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(0));
  }
  return mask;
}

PlanLocalizer::PlanLocalizer(std::unique_ptr<Localizer> vo, const Eigen::Isometry3d& T_body_camera,
                             const cv::Mat& wall_mask, double m_per_px, const Eigen::Affine2d& T_world_plan_px,
                             const PlanLocalizerOptions& options,
                             std::function<void(double, const std::string&, const std::string&)> log)
    : vo_(std::move(vo)),
      T_body_camera_(T_body_camera),
      T_camera_body_(T_body_camera.inverse()),
      options_((options.Validate(), options)),
      matcher_(PlanGrid(wall_mask, m_per_px, options.grid), options.matcher),
      log_(std::move(log)),
      max_sd_m_(std::hypot(wall_mask.cols, wall_mask.rows) * m_per_px),
      P_(options_.start_sd_m * options_.start_sd_m * Eigen::Matrix2d::Identity()),
      var_rad_(options_.start_sd_rad * options_.start_sd_rad) {
  WF_DEMAND(vo_ != nullptr);
  // Plan metres (x = u s, y = (rows - 1 - v) s) -> plan pixels -> world.
  Eigen::Affine2d px_from_m = Eigen::Affine2d::Identity();
  px_from_m.linear() << 1 / m_per_px, 0, 0, -1 / m_per_px;
  px_from_m.translation() << 0, wall_mask.rows - 1;
  const Eigen::Affine2d A = T_world_plan_px * px_from_m;
  const Eigen::Matrix2d L = A.linear();
  if (!((L.transpose() * L - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-3) || L.determinant() < 0) {
    throw wf::InputError(
        "plan_localizer: the plan registration is not a rigid motion of plan metres (its scale must be the "
        "plan's m_per_px, plan y up)");
  }
  T_world_planm_ = Eigen::Isometry2d::Identity();
  T_world_planm_.linear() = Eigen::Rotation2Dd(std::atan2(L(1, 0), L(0, 0))).toRotationMatrix();
  T_world_planm_.translation() = A.translation();
}

Eigen::Isometry2d PlanLocalizer::BodyOnPlane(const Eigen::Isometry3d& T_vo_camera) const {
  const Eigen::Isometry3d T = T_vo_camera * T_camera_body_;
  const Eigen::Vector3d x = T.linear().col(0);
  return Iso(T.translation().x(), T.translation().y(), std::atan2(x.y(), x.x()));
}

std::vector<Eigen::Vector2d> PlanLocalizer::WallPoints(const sensors::RgbdFrame& frame,
                                                       const Eigen::Isometry3d& T_vo_camera, int stride) const {
  std::vector<Eigen::Vector2d> out;
  if (frame.depth_m.empty() || frame.depth_m.type() != CV_32FC1) return out;
  const double cam_h = T_body_camera_.translation().z();
  const double cam_z = T_vo_camera.translation().z();
  const int s = stride;
  const double r2max = options_.max_range_m * options_.max_range_m;
  for (int v = s / 2; v < frame.depth_m.rows; v += s) {
    const float* row = frame.depth_m.ptr<float>(v);
    for (int u = s / 2; u < frame.depth_m.cols; u += s) {
      const double z = row[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d pc = frame.intrinsics.Unproject(u, v, z);
      if (pc.squaredNorm() > r2max) continue;
      const Eigen::Vector3d pw = T_vo_camera * pc;
      const double h = pw.z() - cam_z + cam_h;
      if (h < options_.min_height_m || h > options_.max_height_m) continue;
      out.push_back(pw.head<2>());
    }
  }
  return out;
}

double PlanLocalizer::confidence() const { return std::exp(-MaxSd(P_) / options_.confidence_scale_m); }

Eigen::Matrix3d PlanLocalizer::covariance() const {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c.topLeftCorner<2, 2>() = P_;
  c(2, 2) = var_rad_;
  return c;
}

PoseEstimate PlanLocalizer::Update(const sensors::RgbdFrame& frame) {
  PoseEstimate e = vo_->Update(frame);
  const double t_s = std::chrono::duration<double>(frame.timestamp).count();
  const Eigen::Isometry3d T_vo_camera = e.T_world_camera;
  const Eigen::Isometry2d vo_body = BodyOnPlane(T_vo_camera);
  if (!started_) {
    last_vo_body_ = vo_body;
    last_t_s_ = t_s;
    started_ = true;
  }
  // The pose's uncertainty grows with what the odometry reports walked and turned (its drift), or
  // with time while it is lost (the pose is held, the walker goes on).
  {
    const Eigen::Isometry2d step = last_vo_body_.inverse() * vo_body;
    const double dist = step.translation().norm();
    const double turn = std::abs(AngleOf(step));
    const double dt = std::max(t_s - last_t_s_, 1e-3);
    if (dist > options_.max_speed_mps * dt || turn > options_.max_turn_rate_rad_s * dt) history_.clear();
    double grow = options_.odometry_drift_per_m * dist;
    hypotheses_odometry_m_ += dist;
    if (hypotheses_odometry_m_ > options_.hypothesis_max_m) hypotheses_.clear();
    if (!e.valid) {
      grow += (held_ ? options_.held_lost_growth_mps : options_.lost_growth_mps) * std::max(0.0, t_s - last_t_s_);
    }
    const double sd = std::sqrt(std::max(0.0, 0.5 * P_.trace()));
    P_ += ((sd + grow) * (sd + grow) - sd * sd) * Eigen::Matrix2d::Identity();
    if (MaxSd(P_) > max_sd_m_) P_ *= (max_sd_m_ / MaxSd(P_)) * (max_sd_m_ / MaxSd(P_));
    double sr = std::sqrt(var_rad_) + options_.odometry_drift_rad_per_rad * turn + options_.odometry_drift_rad_per_m * dist;
    // While lost, the walker may go on turning as fast as they last did, and a little more.
    if (!e.valid) {
      sr += (options_.lost_growth_rad_s + turn_rate_rad_s_) * std::max(0.0, t_s - last_t_s_);
    } else {
      turn_rate_rad_s_ = turn / dt;
    }
    var_rad_ = std::min(sr * sr, kPi * kPi);
  }
  last_vo_body_ = vo_body;
  last_t_s_ = t_s;

  if (!e.valid) {
    history_.clear();  // the odometry's poses across a loss are not one frame
    last_scan_.reset();
  } else {
    if (t_s - last_keyframe_s_ >= options_.keyframe_interval_s - 1e-9) {
      history_.push_back({WallPoints(frame, T_vo_camera, options_.pixel_stride)});
      if (static_cast<int>(history_.size()) > options_.history_frames) history_.erase(history_.begin());
      last_keyframe_s_ = t_s;
    }
    if (t_s - last_match_s_ >= options_.match_interval_s - 1e-9 && !history_.empty()) {
      std::vector<Eigen::Vector2d> pts;
      for (const Keyframe& k : history_) pts.insert(pts.end(), k.points_vo.begin(), k.points_vo.end());
      RunMatch(t_s, vo_body, pts, false);
      last_match_s_ = t_s;
    }
  }
  if (confidence() < options_.global_below_confidence && t_s - last_global_s_ >= options_.global_interval_s - 1e-9) {
    // One frame: its pixels at a quarter of the stride (a history's worth of points).
    RunMatch(t_s, vo_body, WallPoints(frame, T_vo_camera, std::max(1, options_.pixel_stride / 4)), true);
    last_global_s_ = t_s;
  }

  e.T_world_camera = LiftToFloor(C_) * T_vo_camera;
  e.position_m = e.T_world_camera.translation().head<2>();
  e.heading_rad = CameraHeadingRad(e.T_world_camera);
  e.confidence = confidence();
  e.covariance = covariance();
  return e;
}

void PlanLocalizer::RunMatch(double t_s, const Eigen::Isometry2d& vo_body,
                             const std::vector<Eigen::Vector2d>& points_vo, bool global) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanLocalizerMatch r;
  r.time_s = t_s;
  r.global = global;
  const Eigen::Isometry2d T_body_vo = vo_body.inverse();
  std::vector<Eigen::Vector2d> body;
  body.reserve(points_vo.size());
  for (const Eigen::Vector2d& p : points_vo) body.push_back(T_body_vo * p);
  const PlanScan scan = LocalGridScan(body, options_.scan_cell_m);
  r.scan_points = static_cast<int>(scan.points_m.size());
  const Eigen::Isometry2d prior_world = C_ * vo_body;
  const Eigen::Isometry2d prior_plan = T_world_planm_.inverse() * prior_world;
  const Pose2 prior{prior_plan.translation().x(), prior_plan.translation().y(), AngleOf(prior_plan)};
  const bool windowed_global = global && MaxSd(P_) <= options_.global_window_below_sd_m;
  const bool heading_unknown = std::sqrt(var_rad_) > options_.sign_max_heading_sd_rad;
  if (r.scan_points < options_.min_scan_points) {
    r.reason = "few points";
  } else {
    r.tried = true;
    PlanMatch m;
    if (global && !windowed_global) {
      m = matcher_.MatchGlobal(scan, options_.min_score, options_.global_modes);
    } else if (global) {
      m = matcher_.Match(scan, prior, SearchWindow{std::max(3 * MaxSd(P_), options_.window.linear_m), kPi},
                         options_.min_score, options_.global_modes);
    } else {
      // The window covers the pose's own uncertainty (3 sd) when that is wider; every heading when
      // the heading is unknown.
      SearchWindow w = options_.window;
      w.linear_m = std::clamp(3 * MaxSd(P_), w.linear_m, std::max(w.linear_m, 4.0));
      w.angular_rad = std::clamp(3 * std::sqrt(var_rad_), w.angular_rad,
                                 std::max(w.angular_rad, heading_unknown ? kPi : kPi / 2));
      m = matcher_.Match(scan, prior, w, options_.min_score, heading_unknown ? options_.global_modes : 2);
    }
    // The direction (world, unit) along which a match that is ambiguous along one direction is so:
    // the long axis of its spread when that is clearly elongated (the poses that score nearly as
    // well line up along the corridor), else the shift from the best to the runner-up; zero when
    // neither is known well enough (the runner-up's shift alone, with the pose metres off, is no
    // guide: a gain across it would move the pose along the corridor by what it does not know).
    auto AmbiguousDirection = [&](const PlanMatch& mm) -> Eigen::Vector2d {
      const Eigen::Matrix2d Rw = T_world_planm_.linear();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Rw * mm.spread.topLeftCorner<2, 2>() * Rw.transpose());
      const Eigen::Vector2d ev = es.eigenvalues();
      if (ev(1) > 0 && ev(1) >= 4 * std::max(ev(0), 0.0)) return es.eigenvectors().col(1).normalized();
      if (MaxSd(P_) > options_.window.linear_m / 3 || mm.modes.size() < 2) return Eigen::Vector2d::Zero();
      const Eigen::Vector2d d = Rw * Eigen::Vector2d(mm.modes[1].pose.x_m - mm.modes[0].pose.x_m,
                                                     mm.modes[1].pose.y_m - mm.modes[0].pose.y_m);
      return d.norm() > 0 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d::Zero();
    };
    // The match against the pose: Mahalanobis distance of the position over P + R (R floored).
    auto Consistent = [&](const PlanMatch& mm) {
      const Eigen::Isometry2d z = T_world_planm_ * Iso(mm.pose.x_m, mm.pose.y_m, mm.pose.theta_rad);
      const Eigen::Vector2d dz = z.translation() - prior_world.translation();
      const Eigen::Matrix2d Rw = T_world_planm_.linear();
      Eigen::Matrix2d S = P_ + Rw * mm.spread.topLeftCorner<2, 2>() * Rw.transpose() +
                          options_.match_floor_sd_m * options_.match_floor_sd_m * Eigen::Matrix2d::Identity();
      if (r.partial) {  // only across the ambiguity
        const Eigen::Vector2d u = AmbiguousDirection(mm);
        S += 1e4 * u * u.transpose();
      }
      const double dth = Wrap(mm.pose.theta_rad + AngleOf(T_world_planm_) - AngleOf(prior_world));
      const double sth = var_rad_ + mm.spread(2, 2) + options_.match_floor_sd_rad * options_.match_floor_sd_rad;
      return dz.dot(S.inverse() * dz) <= options_.gate_sd * options_.gate_sd &&
             dth * dth <= options_.gate_sd * options_.gate_sd * sth;
    };
    if (m.found) {
      last_scan_ = scan;
      last_scan_vo_body_ = vo_body;
      last_scan_score_ = m.score;
    }
    r.score = m.score;
    r.runner_up_score = m.runner_up_score;
    r.pose_plan = m.pose;
    const double ratio = m.score > 0 ? m.runner_up_score / m.score : 1.0;
    // With the heading unknown a tracking match is a global one within its window: as strict.
    const double max_amb = global || heading_unknown ? options_.global_max_ambiguity : options_.max_ambiguity;
    // Ambiguous along one direction only: the runner-up is the best shifted (a corridor whose walls
    // look the same a metre on), at the same heading. Then the match still fixes the heading and
    // the position across that direction (AmbiguousDirection).
    Eigen::Vector2d along = Eigen::Vector2d::Zero();
    if (m.found && m.score >= options_.min_score && ratio > max_amb && !global && m.modes.size() >= 2 &&
        AngleDiffRad(m.modes[1].pose.theta_rad, m.modes[0].pose.theta_rad) <= options_.partial_max_turn_rad) {
      along = AmbiguousDirection(m);
      r.partial = along.norm() > 0;
    }
    if (!m.found || m.score < options_.min_score) {
      r.reason = "low score";
      // Nothing in the window fits: the pose may be off by more than it believes.
      if (!global) Widen(1.5);
    } else if (ratio > max_amb && !r.partial) {
      r.reason = "ambiguous";
      if (global || heading_unknown) {
        // Its modes are hypotheses a sign can choose between.
        hypotheses_.clear();
        hypotheses_odometry_m_ = 0;
        for (const PlanMode& mode : m.modes) {
          if (mode.score < options_.min_score) continue;
          hypotheses_.push_back(T_world_planm_ * Iso(mode.pose.x_m, mode.pose.y_m, mode.pose.theta_rad) *
                                vo_body.inverse());
        }
      }
    } else if ((!global || windowed_global) && !Consistent(m)) {
      r.reason = "disagrees with the odometry";
      Widen(2);
      r.partial = false;
    } else {
      r.accepted = !r.partial;
      // A pending relocation stands: the walls the window about a wrong pose offers (a corridor
      // repeats) say nothing against a sign that named a room metres away.
      if (r.accepted) hypotheses_.clear();
      if (r.partial) r.reason = "ambiguous along the walls: heading and cross position only";
      const Eigen::Isometry2d meas = T_world_planm_ * Iso(m.pose.x_m, m.pose.y_m, m.pose.theta_rad);
      const Eigen::Matrix2d Rw = T_world_planm_.linear();
      Eigen::Matrix2d R = Rw * m.spread.topLeftCorner<2, 2>() * Rw.transpose() +
                          options_.match_floor_sd_m * options_.match_floor_sd_m * Eigen::Matrix2d::Identity();
      if (r.partial) {  // says nothing along the ambiguity
        const Eigen::Vector2d u = along.normalized();
        R += 1e4 * u * u.transpose();
      }
      const double Rr = m.spread(2, 2) + options_.match_floor_sd_rad * options_.match_floor_sd_rad;
      Eigen::Matrix2d K = P_ * (P_ + R).inverse();
      double kr = var_rad_ / (var_rad_ + Rr);
      if (global) {  // the held pose says nothing: the match replaces it
        K.setIdentity();
        kr = 1;
        P_ = R;
        var_rad_ = Rr;
      } else {
        P_ = (Eigen::Matrix2d::Identity() - K) * P_;
        P_ = 0.5 * (P_ + P_.transpose()).eval();
        var_rad_ = (1 - kr) * var_rad_;
      }
      const Eigen::Vector2d dxy = K * (meas.translation() - prior_world.translation());
      const double dth = kr * Wrap(AngleOf(meas) - AngleOf(prior_world));
      const Eigen::Isometry2d now = Iso(prior_world.translation().x() + dxy.x(),
                                        prior_world.translation().y() + dxy.y(), AngleOf(prior_world) + dth);
      C_ = now * vo_body.inverse();
      r.correction_m = dxy;
      r.correction_rad = dth;
    }
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (r.tried) {
    (global ? stats_.global_matches : stats_.matches)++;
    if (r.accepted) (global ? stats_.global_accepted : stats_.accepted)++;
    if (r.partial) stats_.partial++;
    (global ? stats_.global_ms_total : stats_.match_ms_total) += r.ms;
  }
  if (log_) {
    char b[400];
    std::snprintf(b, sizeof(b),
                  "%s: %d pts, score %.3f runner-up %.3f, %s%s, moved %.2f m %.1f deg, sd %.2f m %.1f deg, "
                  "confidence %.2f, %.2f ms (%ld of %ld tracking matches accepted, %ld partly, %.2f ms mean)",
                  !global ? "tracking" : windowed_global ? "global (3 sd about the pose)" : "global (whole plan)", r.scan_points, r.score, r.runner_up_score,
                  r.accepted ? "accepted" : r.partial ? "partly: " : "rejected: ", r.reason.c_str(), r.correction_m.norm(),
                  r.correction_rad * 180 / kPi, MaxSd(P_), std::sqrt(var_rad_) * 180 / kPi, confidence(), r.ms,
                  stats_.accepted, stats_.matches, stats_.partial, stats_.matches ? stats_.match_ms_total / stats_.matches : 0.0);
    log_(t_s, "plan_match", b);
  }
  last_match_ = r;
}


void PlanLocalizer::Widen(double factor) {
  P_ *= factor;
  var_rad_ = std::min(factor * var_rad_, kPi * kPi);
}

void PlanLocalizer::SetSignLandmarks(std::vector<SignLandmark> landmarks, const SignLandmarkOptions& options) {
  options.Validate();
  landmarks_ = std::move(landmarks);
  sign_options_ = options;
}

bool PlanLocalizer::WantsHeadFrame(double t_s) {
  if (landmarks_.empty() || !started_) return false;
  const PlanLocalizerOptions& o = options_;
  const Eigen::Isometry2d pose = C_ * last_vo_body_;
  const Eigen::Isometry2d since = last_ask_pose_.inverse() * pose;
  bool want = false;
  if (confidence() < o.global_below_confidence) {
    want = t_s - last_ask_s_ >= o.sign_lost_interval_s - 1e-9;
  } else if (t_s - last_ask_s_ >= o.sign_min_interval_s - 1e-9 &&
             (since.translation().norm() >= o.sign_min_move_m || std::abs(AngleOf(since)) >= o.sign_min_turn_rad)) {
    const Eigen::Vector3d x(pose.translation().x(), pose.translation().y(), AngleOf(pose));
    for (const SignLandmark& l : landmarks_) {
      for (int side : {1, -1}) {
        const Eigen::Vector2d place = l.door_m + side * sign_options_.side_offset_m * l.along;
        const Eigen::Vector2d rb = SignMeasurement(x, place, sign_options_.head_offset_m);
        if (rb(0) <= o.sign_ask_within_m && std::abs(rb(1)) <= o.sign_ask_bearing_rad) want = true;
      }
      if (want) break;
    }
  }
  if (want) {
    last_ask_s_ = t_s;
    last_ask_pose_ = pose;
    ++stats_.head_frames;
  }
  return want;
}

std::optional<SignFix> PlanLocalizer::Relocate(const SignSighting& s, const Eigen::Vector3d& x, double t_s,
                                               std::string* how) {
  // Where does the sign put the walker with the position unknown?
  Eigen::Matrix3d Pr = covariance();
  Pr.topLeftCorner<2, 2>() = options_.relocate_sd_m * options_.relocate_sd_m * Eigen::Matrix2d::Identity();
  const SignFix r = FixFromSign(x, Pr, s, landmarks_, sign_options_);
  if (!r.accepted) return std::nullopt;
  // The first placement, carried along by the odometry since: does this one, of another sign, agree
  // with it (their positions within the gate of both covariances)? Then this sighting updates it.
  if (relocate_C_ && t_s - relocate_s_ <= options_.relocate_within_s && r.landmark != relocate_landmark_) {
    const Eigen::Isometry2d first_pose = (*relocate_C_) * last_vo_body_;
    const Eigen::Vector3d first(first_pose.translation().x(), first_pose.translation().y(), AngleOf(first_pose));
    const Eigen::Vector2d d = r.pose.head<2>() - first.head<2>();
    const Eigen::Matrix2d S = r.covariance.topLeftCorner<2, 2>() + relocate_P_.topLeftCorner<2, 2>();
    if (d.dot(S.ldlt().solve(d)) <= sign_options_.gate_chi2) {
      SignFix g = FixFromSign(first, relocate_P_, s, landmarks_, sign_options_);
      if (g.accepted) {
        // No surer than which side of its door each sign hangs on (the fit may have taken the wrong
        // one): later matches and signs narrow it.
        const double floor = sign_options_.side_offset_m * sign_options_.side_offset_m;
        g.covariance.topLeftCorner<2, 2>() += floor * Eigen::Matrix2d::Identity();
        *how = "; relocated (a second sign agrees)";
        ++stats_.relocations;
        relocate_C_.reset();
        return g;
      }
    }
  }
  relocate_C_ = Iso(r.pose(0), r.pose(1), r.pose(2)) * last_vo_body_.inverse();
  relocate_P_ = r.covariance;
  relocate_s_ = t_s;
  relocate_landmark_ = r.landmark;
  *how = "; a relocation is pending";
  return std::nullopt;
}

Eigen::Matrix3d PlanLocalizer::HypothesisCovariance() const {
  const double m2 = options_.hypothesis_sd_m * options_.hypothesis_sd_m;
  return Eigen::Vector3d(m2, m2, options_.hypothesis_sd_rad * options_.hypothesis_sd_rad).asDiagonal();
}

bool PlanLocalizer::SamePlace(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double step = 2 * kPi / options_.sign_circle_headings;
  return std::abs(Wrap(a(2) - b(2))) <= 2.5 * step &&
         (a.head<2>() - b.head<2>()).norm() <= 2 * sign_options_.side_offset_m + options_.window.linear_m;
}

SignFix PlanLocalizer::FixOnSignCircle(const SignSighting& s, const Eigen::Vector3d& x, std::string* how) const {
  const SignLandmarkOptions& so = sign_options_;
  SignFix out;
  out.text = s.text;
  out.pose = x;
  out.covariance = covariance();
  out.reason = SightingUnusable(s, landmarks_, so);
  if (!out.reason.empty()) return out;
  if (!last_scan_) {
    out.reason = "no scan to check its placements against";
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto ms = [&]() { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
  const Eigen::Matrix3d Ph = HypothesisCovariance();
  const Eigen::LDLT<Eigen::Matrix2d> S =
      (P_ + (s.range_sd_m * s.range_sd_m + so.side_offset_m * so.side_offset_m) * Eigen::Matrix2d::Identity()).ldlt();
  const double step = 2 * kPi / options_.sign_circle_headings;
  // The walls may shift a placement by what the sighting leaves open (its range, the plate's place).
  const double reach = std::clamp(s.range_sd_m + so.offset_sd_m, options_.hypothesis_sd_m, options_.window.linear_m);
  struct Placement {
    Eigen::Vector3d pose;  // body (x, y, heading), world plane
    size_t landmark;
    int side;
    double score;   // the walls'
    double weight;  // ... times the position prior's likelihood ratio, exp(-chi2 / 2)
  };
  std::vector<Placement> agreed;
  int tried = 0;
  for (size_t li = 0; li < landmarks_.size(); ++li) {
    const SignLandmark& l = landmarks_[li];
    if (!wf::SameTextIgnoringCase(l.text, s.text)) continue;
    // The wall's normal toward the hall (the door's entry side), when the schema gives it.
    const Eigen::Vector2d hall(l.along.y(), -l.along.x());
    for (int side : l.along.squaredNorm() > 0 ? std::vector<int>{1, -1} : std::vector<int>{0}) {
      const Eigen::Vector2d place = l.door_m + side * so.side_offset_m * l.along;
      // The line of sight from the head camera to the plate at body heading th, and the body pose
      // that sees the plate there.
      auto Ray = [&](double th) { return Eigen::Vector2d(std::cos(th + s.bearing_rad), std::sin(th + s.bearing_rad)); };
      auto OnCircle = [&](double th) {
        const Eigen::Vector2d body = place - s.range_m * Ray(th) - Eigen::Rotation2Dd(th) * so.head_offset_m;
        return Eigen::Vector3d(body.x(), body.y(), th);
      };
      for (int k = 0; k < options_.sign_circle_headings; ++k) {
        const double th = -kPi + k * step;
        if (side != 0 && Ray(th).dot(hall) >= 0) continue;  // a plate faces the hall: seen from there
        const Eigen::Vector2d body = OnCircle(th).head<2>();
        const Eigen::Vector2d d = body - x.head<2>();
        const double chi2 = d.dot(S.solve(d));
        if (chi2 > so.gate_chi2) continue;
        ++tried;
        // The walls the last scan saw, from its body pose, were the walker now there.
        const Eigen::Isometry2d at_scan =
            T_world_planm_.inverse() * Iso(body.x(), body.y(), th) * last_vo_body_.inverse() * last_scan_vo_body_;
        const PlanMatch m = matcher_.Match(
            *last_scan_, Pose2{at_scan.translation().x(), at_scan.translation().y(), AngleOf(at_scan)},
            SearchWindow{reach, step / 2}, options_.min_score, 1);
        if (!m.found || m.score < options_.global_max_ambiguity * last_scan_score_) continue;
        // The walls' heading; the position from the sign at it (the walls along a corridor fit a
        // band: their position says nothing along it).
        const Eigen::Isometry2d now =
            T_world_planm_ * Iso(m.pose.x_m, m.pose.y_m, m.pose.theta_rad) * last_scan_vo_body_.inverse() * last_vo_body_;
        agreed.push_back({OnCircle(AngleOf(now)), li, side, m.score, m.score * std::exp(-0.5 * chi2)});
      }
    }
  }
  // Placements of one plate a step or two apart in heading are one place; the best of each.
  auto near_heading = [&](const Placement& a, const Placement& b) {
    return std::abs(Wrap(a.pose(2) - b.pose(2))) <= 2.5 * step;
  };
  std::sort(agreed.begin(), agreed.end(), [](const Placement& a, const Placement& b) { return a.weight > b.weight; });
  std::vector<Placement> places;
  for (const Placement& p : agreed) {
    if (std::none_of(places.begin(), places.end(), [&](const Placement& q) {
          return q.landmark == p.landmark && q.side == p.side && near_heading(p, q);
        })) {
      places.push_back(p);
    }
  }
  char b[220];
  if (places.empty()) {
    out.reason = "no place about the sign fits the walls";
    std::snprintf(b, sizeof(b), "; %d placements tried, %.1f ms", tried, ms());
    *how += b;
    return out;
  }
  // As likely as the best (max_ambiguity): the other side of the same door at the same heading
  // leaves the side open; anything else makes the sighting ambiguous.
  const Placement& best = places.front();
  Eigen::Matrix3d P = Ph;
  Eigen::Vector3d prior = best.pose;
  int rivals = 0;
  for (size_t i = 1; i < places.size(); ++i) {
    if (places[i].weight <= options_.max_ambiguity * best.weight) break;  // sorted
    ++rivals;
    if (places[i].landmark != best.landmark || !near_heading(places[i], best)) {
      out.reason = "places about the sign not told apart";
      std::snprintf(b, sizeof(b), "; %zu places of %d placements tried, runner-up weight %.2f of the best, %.1f ms",
                    places.size(), tried, places[i].weight / best.weight, ms());
      *how += b;
      return out;
    }
    // The door's centre between the two, the side's offset as spread along the wall.
    const Eigen::Vector2d along = landmarks_[best.landmark].along;
    prior.head<2>() = 0.5 * (best.pose.head<2>() + places[i].pose.head<2>());
    P.topLeftCorner<2, 2>() += so.side_offset_m * so.side_offset_m * along * along.transpose();
  }
  SignFix f = FixFromSign(prior, P, s, landmarks_, so);
  if (!f.accepted) {
    out.reason = "the place about the sign does not fit it (" + f.reason + ")";
    return out;
  }
  std::snprintf(b, sizeof(b),
                "; about the sign, the walls and the prior fit one place%s (walls %.3f of the scan's best %.3f; "
                "%zu places of %d placements tried, %.1f ms)",
                rivals > 0 ? ", either side of its door" : "", best.score, last_scan_score_, places.size(), tried, ms());
  *how += b;
  return f;
}

std::vector<Eigen::Isometry2d> PlanLocalizer::hypotheses() const {
  std::vector<Eigen::Isometry2d> out;
  for (const Eigen::Isometry2d& C : hypotheses_) out.push_back(C * last_vo_body_);
  return out;
}

std::vector<SignFix> PlanLocalizer::ObserveSigns(const std::vector<SignSighting>& sightings, double t_s) {
  std::vector<SignFix> fixes;
  auto vec = [](const Eigen::Isometry2d& T) {
    return Eigen::Vector3d(T.translation().x(), T.translation().y(), AngleOf(T));
  };
  for (const SignSighting& s : sightings) {
    ++stats_.sign_sightings;
    const Eigen::Vector3d x = vec(C_ * last_vo_body_);
    SignFix f;
    std::string how;
    const bool heading_unsure = std::sqrt(var_rad_) > options_.sign_max_heading_sd_rad;
    if (!hypotheses_.empty()) {
      // Fitted from each hypothesis; taken when exactly one agrees and the walls about the sign
      // agree with it (the modes are a sample: the walker may stand at none of them).
      const Eigen::Matrix3d Ph = HypothesisCovariance();
      std::vector<SignFix> per;
      int agree = 0, chosen = -1;
      for (size_t k = 0; k < hypotheses_.size(); ++k) {
        per.push_back(FixFromSign(vec(hypotheses_[k] * last_vo_body_), Ph, s, landmarks_, sign_options_));
        if (per.back().accepted) {
          ++agree;
          chosen = static_cast<int>(k);
        }
      }
      char b[96];
      std::snprintf(b, sizeof(b), agree == 1 ? "; hypothesis %d of %zu chosen" : "; %d of %zu hypotheses agree",
                    agree == 1 ? chosen + 1 : agree, hypotheses_.size());
      how = b;
      const SignFix circle = last_scan_ ? FixOnSignCircle(s, x, &how) : SignFix{};
      if (agree == 1 && (!last_scan_ || (circle.accepted && SamePlace(circle.pose, per[chosen].pose)))) {
        f = per[chosen];
        ++stats_.hypotheses_resolved;
      } else if (circle.accepted) {
        f = circle;
        how += agree == 1 ? ", not the hypothesis" : "";
        ++stats_.hypotheses_resolved;
        ++stats_.sign_circle_fixes;
      } else {
        f = per.front();
        f.accepted = false;
        f.reason = agree > 1    ? "the hypotheses are not told apart"
                   : agree == 1 ? "the walls do not confirm the hypothesis (" + circle.reason + ")"
                                : "no hypothesis agrees (" + f.reason + ")";
        f.pose = x;
        f.covariance = covariance();
      }
    } else if (heading_unsure && last_scan_) {
      // Every heading about the sign, checked against the walls (see Hypotheses above).
      f = FixOnSignCircle(s, x, &how);
      if (f.accepted) ++stats_.sign_circle_fixes;
    } else if (heading_unsure) {
      f.text = s.text;
      f.pose = x;
      f.reason = "heading too uncertain";
    } else {
      f = FixFromSign(x, covariance(), s, landmarks_, sign_options_);
      if (!f.accepted && f.reason.rfind("disagrees", 0) == 0) {
        ++stats_.sign_disagreements;
        Widen(1.5);
        if (f.chi2 > options_.relocate_chi2) {
          if (std::optional<SignFix> r = Relocate(s, x, t_s, &how)) f = *r;
        }
      }
    }
    if (f.accepted) {
      relocate_C_.reset();
      ++stats_.sign_fixes;
      P_ = f.covariance.topLeftCorner<2, 2>();
      var_rad_ = std::clamp(f.covariance(2, 2), 1e-8, kPi * kPi);
      C_ = Iso(f.pose(0), f.pose(1), f.pose(2)) * last_vo_body_.inverse();
      hypotheses_.clear();
    }
    if (log_) {
      char b[640];
      const Eigen::Vector2d moved = f.pose.head<2>() - x.head<2>();
      std::snprintf(b, sizeof(b),
                    "\"%s\" at %.2f m, %.1f deg: %s%s%s, chi2 %.2f, side %s, moved %.2f m %.1f deg, sd %.2f m %.1f deg, "
                    "confidence %.2f (%ld fixes of %ld sightings)",
                    s.text.c_str(), s.range_m, s.bearing_rad * 180 / kPi, f.accepted ? "fix" : "no fix: ",
                    f.reason.c_str(), how.c_str(), f.chi2, f.side > 0 ? "+" : f.side < 0 ? "-" : "either", moved.norm(),
                    Wrap(f.pose(2) - x(2)) * 180 / kPi, MaxSd(P_), std::sqrt(var_rad_) * 180 / kPi, confidence(),
                    stats_.sign_fixes, stats_.sign_sightings);
      log_(t_s, "sign_fix", b);
    }
    fixes.push_back(std::move(f));
  }
  return fixes;
}

}  // namespace navstack
