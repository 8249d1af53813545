#include "navstack/localization/sign_landmarks.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "belt_model/belt_geometry.h"
#include "common/check_option.h"
#include "common/text.h"

namespace navstack {
namespace {

void Check(bool ok, const std::string& field, double value, const std::string& expectation) {
  wf::CheckOption(ok, "sign_landmarks." + field, value, expectation);
}

// One candidate place of a landmark and the fit of the sighting to it.
struct Fit {
  int landmark = -1;
  int side = 0;
  double chi2 = 1e300;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

// Iterated EKF update of (prior, P) by the sighting of a landmark at `place` with spread `place_cov`.
Fit FitPlace(const Eigen::Vector3d& prior, const Eigen::Matrix3d& P, const SignSighting& s,
             const Eigen::Vector2d& place, const Eigen::Matrix2d& place_cov, const SignLandmarkOptions& o) {
  const Eigen::Vector2d z(s.range_m, s.bearing_rad);
  const Eigen::Matrix2d R = Eigen::Vector2d(s.range_sd_m * s.range_sd_m, s.bearing_sd_rad * s.bearing_sd_rad).asDiagonal();
  Eigen::Vector3d x = prior;
  Fit f;
  for (int it = 0; it < o.iterations; ++it) {
    Eigen::Matrix<double, 2, 3> H;
    Eigen::Matrix2d J;
    const Eigen::Vector2d h = SignMeasurement(x, place, o.head_offset_m, &H, &J);
    const Eigen::Matrix2d S = H * P * H.transpose() + R + J * place_cov * J.transpose();
    const Eigen::Matrix<double, 3, 2> K = P * H.transpose() * S.inverse();
    // The innovation linearised at x (the iterated form: residual at x plus H (x - prior)).
    Eigen::Vector2d nu = z - h;
    nu(1) = belt_model::WrapAngle(nu(1));
    Eigen::Vector3d dx = x - prior;
    dx(2) = belt_model::WrapAngle(dx(2));
    const Eigen::Vector2d innov = nu + H * dx;
    Eigen::Vector3d next = prior + K * innov;
    next(2) = belt_model::WrapAngle(next(2));
    f.chi2 = innov.dot(S.ldlt().solve(innov));
    f.covariance = (Eigen::Matrix3d::Identity() - K * H) * P;
    const double step = (next.head<2>() - x.head<2>()).norm() + std::abs(belt_model::WrapAngle(next(2) - x(2)));
    x = next;
    if (step < 1e-6) break;
  }
  f.pose = x;
  f.covariance = 0.5 * (f.covariance + f.covariance.transpose()).eval();
  return f;
}

}  // namespace

void SignLandmarkOptions::Validate() const {
  Check(side_offset_m >= 0 && side_offset_m <= 3, "side_offset_m", side_offset_m, "must be in [0, 3]");
  Check(offset_sd_m > 0 && offset_sd_m <= 3, "offset_sd_m", offset_sd_m, "must be in (0, 3]");
  Check(plate_height_m > 0 && plate_height_m <= 2, "plate_height_m", plate_height_m, "must be in (0, 2]");
  Check(plate_size_sd >= 0 && plate_size_sd <= 1, "plate_size_sd", plate_size_sd, "must be in [0, 1]");
  Check(pixel_sd_px > 0 && pixel_sd_px <= 20, "pixel_sd_px", pixel_sd_px, "must be in (0, 20]");
  Check(bearing_floor_sd_rad >= 0 && bearing_floor_sd_rad <= 1, "bearing_floor_sd_rad", bearing_floor_sd_rad,
        "must be in [0, 1]");
  Check(camera_height_m >= 0 && camera_height_m <= 3, "camera_height_m", camera_height_m, "must be in [0, 3]");
  Check(sign_height_m >= 0 && sign_height_m <= 3, "sign_height_m", sign_height_m, "must be in [0, 3]");
  Check(max_height_error_m >= 0 && max_height_error_m <= 3, "max_height_error_m", max_height_error_m,
        "must be in [0, 3]");
  Check(max_range_m > 0 && max_range_m <= 50, "max_range_m", max_range_m, "must be in (0, 50]");
  Check(std::isfinite(head_offset_m.x()) && std::abs(head_offset_m.x()) <= 1, "head_offset_m.x", head_offset_m.x(),
        "must be within 1 m of the body's centre");
  Check(std::isfinite(head_offset_m.y()) && std::abs(head_offset_m.y()) <= 1, "head_offset_m.y", head_offset_m.y(),
        "must be within 1 m of the body's centre");
  Check(gate_chi2 > 0, "gate_chi2", gate_chi2, "must be positive");
  Check(side_margin_chi2 >= 0, "side_margin_chi2", side_margin_chi2, "must be >= 0");
  Check(iterations >= 1 && iterations <= 50, "iterations", iterations, "must be in [1, 50]");
}

std::vector<SignLandmark> SignLandmarksFromSchema(const Schema& schema, const PlanRegistration& registration) {
  std::vector<SignLandmark> out;
  for (const SchemaRoom& r : schema.rooms()) {
    if (!r.door_px) continue;
    SignLandmark l;
    l.text = r.label;
    l.door_m = registration.ToWorld(*r.door_px);
    if (r.entry_px) {
      const Eigen::Vector2d n = registration.ToWorld(*r.entry_px) - l.door_m;
      if (n.norm() > 1e-6) l.along = Eigen::Vector2d(-n.y(), n.x()).normalized();
    }
    out.push_back(l);
  }
  return out;
}

std::optional<SignSighting> SightSign(const SignReading& r, const sensors::CameraIntrinsics& k,
                                      const SignLandmarkOptions& o) {
  if (r.text_only || r.plate_height_px <= 0 || k.fx <= 0 || k.fy <= 0) return std::nullopt;
  const double z_m = k.fy * o.plate_height_m / r.plate_height_px;  // along the optical axis
  const double u = r.box_px.x + 0.5 * r.box_px.width, v = r.box_px.y + 0.5 * r.box_px.height;
  const double x_m = (u - k.cx) / k.fx * z_m;  // to the right
  SignSighting s;
  s.text = r.text;
  s.range_m = std::hypot(z_m, x_m);
  s.bearing_rad = std::atan2(-x_m, z_m);
  s.height_m = o.camera_height_m - (v - k.cy) / k.fy * z_m;
  s.range_sd_m = s.range_m * std::hypot(o.pixel_sd_px / r.plate_height_px, o.plate_size_sd);
  s.bearing_sd_rad = o.pixel_sd_px / k.fx + o.bearing_floor_sd_rad;
  return s;
}

Eigen::Vector2d SignMeasurement(const Eigen::Vector3d& pose, const Eigen::Vector2d& place,
                                const Eigen::Vector2d& head_offset_m, Eigen::Matrix<double, 2, 3>* H_pose,
                                Eigen::Matrix2d* H_place) {
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  const Eigen::Vector2d cam = pose.head<2>() + Eigen::Vector2d(c * head_offset_m.x() - s * head_offset_m.y(),
                                                                s * head_offset_m.x() + c * head_offset_m.y());
  const Eigen::Vector2d d = place - cam;
  const double r2 = std::max(d.squaredNorm(), 1e-12), r = std::sqrt(r2);
  const Eigen::Vector2d out(r, belt_model::WrapAngle(std::atan2(d.y(), d.x()) - pose(2)));
  // d(range)/d(place) = d^T / r; d(atan2)/d(place) = (-d_y, d_x) / r^2; the camera moves opposite.
  Eigen::Matrix2d Jd;
  Jd << d.x() / r, d.y() / r, -d.y() / r2, d.x() / r2;
  if (H_place) *H_place = Jd;
  if (H_pose) {
    const Eigen::Vector2d dcam_dtheta(-s * head_offset_m.x() - c * head_offset_m.y(),
                                      c * head_offset_m.x() - s * head_offset_m.y());
    H_pose->leftCols<2>() = -Jd;
    H_pose->col(2) = -Jd * dcam_dtheta;
    (*H_pose)(1, 2) -= 1.0;
  }
  return out;
}

std::string SightingUnusable(const SignSighting& sighting, const std::vector<SignLandmark>& landmarks,
                             const SignLandmarkOptions& o) {
  if (std::abs(sighting.height_m - o.sign_height_m) > o.max_height_error_m) return "not at a door sign's height";
  if (sighting.range_m > o.max_range_m) return "too far to range";
  if (std::none_of(landmarks.begin(), landmarks.end(),
                   [&](const SignLandmark& l) { return wf::SameTextIgnoringCase(l.text, sighting.text); })) {
    return "no such room on the plan";
  }
  return "";
}

SignFix FixFromSign(const Eigen::Vector3d& prior, const Eigen::Matrix3d& P, const SignSighting& sighting,
                    const std::vector<SignLandmark>& landmarks, const SignLandmarkOptions& o) {
  SignFix out;
  out.text = sighting.text;
  out.pose = prior;
  out.covariance = P;
  out.reason = SightingUnusable(sighting, landmarks, o);
  if (!out.reason.empty()) return out;
  const Eigen::Matrix2d spread = o.offset_sd_m * o.offset_sd_m * Eigen::Matrix2d::Identity();
  std::vector<Fit> fits;
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const SignLandmark& l = landmarks[i];
    if (!wf::SameTextIgnoringCase(l.text, sighting.text)) continue;
    if (l.along.squaredNorm() == 0) {
      // The wall's direction unknown: the door's centre, the offset as spread all round.
      Fit f = FitPlace(prior, P, sighting, l.door_m,
                       spread + o.side_offset_m * o.side_offset_m * Eigen::Matrix2d::Identity(), o);
      f.landmark = static_cast<int>(i);
      fits.push_back(f);
      continue;
    }
    for (int side : {1, -1}) {
      Fit f = FitPlace(prior, P, sighting, l.door_m + side * o.side_offset_m * l.along, spread, o);
      f.landmark = static_cast<int>(i);
      f.side = side;
      fits.push_back(f);
    }
  }
  std::sort(fits.begin(), fits.end(), [](const Fit& a, const Fit& b) { return a.chi2 < b.chi2; });
  Fit best = fits.front();
  out.landmark = best.landmark;
  out.side = best.side;
  out.chi2 = best.chi2;
  if (best.chi2 > o.gate_chi2) {
    out.reason = "disagrees with the pose";
    return out;
  }
  // Other candidates as likely as the best (within the gate and side_margin_chi2 of it): another
  // door of that name makes the sighting ambiguous; the other side of the same door leaves the side open.
  bool side_open = false;
  for (size_t j = 1; j < fits.size(); ++j) {
    const Fit& f = fits[j];
    if (f.chi2 > o.gate_chi2 || f.chi2 - best.chi2 > o.side_margin_chi2) break;  // sorted
    if (f.landmark != best.landmark) {
      out.reason = "ambiguous: two doors of " + sighting.text + " fit";
      return out;
    }
    side_open = true;
  }
  if (side_open) {
    // Either side of the door: the door's centre, the offset as spread along the wall.
    const SignLandmark& l = landmarks[best.landmark];
    const int landmark = best.landmark;
    best = FitPlace(prior, P, sighting, l.door_m,
                    spread + o.side_offset_m * o.side_offset_m * l.along * l.along.transpose(), o);
    best.landmark = landmark;
    out.side = 0;
    out.chi2 = best.chi2;
  }
  out.accepted = true;
  out.pose = best.pose;
  out.covariance = best.covariance;
  return out;
}

}  // namespace navstack
