#include "navstack/localization/feature_vo.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <opencv2/flann.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "common/check_option.h"
#include "common/error.h"

namespace navstack {

// FLANN's single kd-tree (exact search with eps = 0), kept out of the header.
struct FeatureVo::KdTree {
  cvflann::Matrix<float> data;
  cvflann::KDTreeSingleIndex<cvflann::L2_Simple<float>> index;
  cvflann::SearchParams search{-1, 0.0f, false};
  explicit KdTree(const cvflann::Matrix<float>& m)
      : data(m), index(data, cvflann::KDTreeSingleIndexParams(10, true)) {
    index.buildIndex();
  }
};
void FeatureVo::KdTreeDeleter::operator()(KdTree* tree) const { delete tree; }

namespace {

// The index's rebuild policy (see the header). A Kalman update moving a feature further than
// kMaxDriftM from where the tree holds it takes it out of the tree (the tree's search bound widens by
// the largest move of those left in it); the tree is rebuilt when more than kMaxUnindexed features
// are out of it (each query checks them one by one) or kMaxDroppedFraction of its slots are
// tombstones. On the long ping-pong run with the model at its bound (vo_bench --long 18000) about 6
// features a frame move out and the tree is rebuilt every ~5 frames; 16 or 32 here cost the same.
constexpr size_t kMaxUnindexed = 32;
constexpr double kMaxDroppedFraction = 0.25;
constexpr double kMaxDriftM = 0.005;

// FLANN's result set for the nearest model feature by its current position: a tree reports what is
// within the bound by the positions it was built with (slot -> model feature by `slot_model`, -1 a
// dropped one); the bound is the best current distance so far widened by the drift since the build
// (and a little for single-precision rounding), so nothing now nearer is pruned.
class NearestNow : public cvflann::ResultSet<float> {
 public:
  NearestNow(const float* query, const std::vector<float>& current, float max_d2)
      : q_(query), current_(current), best_d2_(max_d2) {}
  void Search(cvflann::KDTreeSingleIndex<cvflann::L2_Simple<float>>& index,
              const cvflann::SearchParams& params, const std::vector<int>& slot_model, double drift_m) {
    slot_model_ = &slot_model;
    drift_m_ = drift_m;
    Bound();
    index.findNeighbors(*this, q_, params);
  }
  // The model features not in the tree (model indices), one by one.
  void Scan(const std::vector<int>& models) {
    for (int m : models) Consider(m);
  }
  int best() const { return best_; }

  bool full() const override { return true; }
  void addPoint(float /*d2 at the build*/, int slot) override {
    const int m = (*slot_model_)[slot];
    if (m >= 0) Consider(m);
  }
  float worstDist() const override { return worst_d2_; }

 private:
  void Consider(int m) {
    // The distance FLANN computes, from the feature's current point.
    const float d2 = cvflann::L2_Simple<float>()(q_, &current_[3 * static_cast<size_t>(m)], 3);
    // Within the gate; the nearest, ties to the lower model index (runs are deterministic).
    if (best_ < 0 ? d2 <= best_d2_ : d2 < best_d2_ || (d2 == best_d2_ && m < best_)) {
      best_ = m;
      best_d2_ = d2;
      Bound();
    }
  }
  void Bound() {
    const double r = std::sqrt(static_cast<double>(best_d2_)) + drift_m_;
    worst_d2_ = static_cast<float>(r * r * (1 + 1e-4) + 1e-12);
  }
  const float* q_;
  const std::vector<float>& current_;
  const std::vector<int>* slot_model_ = nullptr;
  double drift_m_ = 0;
  int best_ = -1;
  float best_d2_;
  float worst_d2_ = 0;
};

using Clock = std::chrono::steady_clock;

// A pair slot for a feature near a model feature but outside the association gate: neither an
// update nor a new feature (most are the same point measured badly; inserting them would fill the
// model with duplicates that crowd out the features worth keeping).
constexpr int kAmbiguous = -2;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void Check(bool ok, const std::string& field, double value, const std::string& rule) {
  wf::CheckOption(ok, "vo." + field, value, rule);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Weighted closed-form rigid fit (Horn / Umeyama without scale): T minimising
// sum w_i |T a_i - b_i|^2.
Eigen::Isometry3d WeightedRigidFit(const std::vector<Eigen::Vector3d>& a,
                                   const std::vector<Eigen::Vector3d>& b,
                                   const std::vector<double>& w) {
  double sw = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) {
    sw += w[i];
    ca += w[i] * a[i];
    cb += w[i] * b[i];
  }
  ca /= sw;
  cb /= sw;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) h += w[i] * (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  t.translation() = cb - t.linear() * ca;
  return t;
}

double RotationAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

// The motion `m` scaled in time by `s` (angle-axis and translation scaled together).
Eigen::Isometry3d ScaleMotion(const Eigen::Isometry3d& m, double s) {
  Eigen::AngleAxisd aa(m.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(aa.angle() * s, aa.axis()).toRotationMatrix();
  out.translation() = m.translation() * s;
  return out;
}

}  // namespace

void FeatureVoOptions::Validate() const {
  Check(max_features >= 10 && max_features <= 5000, "max_features", max_features,
        "must be in [10, 5000]");
  Check(corner_quality > 0 && corner_quality < 1, "corner_quality", corner_quality,
        "must be in (0, 1)");
  Check(min_corner_distance_px >= 1, "min_corner_distance_px", min_corner_distance_px,
        "must be >= 1");
  Check(corner_block_size >= 3 && corner_block_size <= 15, "corner_block_size", corner_block_size,
        "must be in [3, 15]");
  Check(image_noise_sigma > 0 && image_noise_sigma <= 50, "image_noise_sigma", image_noise_sigma,
        "must be in (0, 50]");
  Check(min_corner_snr >= 0, "min_corner_snr", min_corner_snr, "must be >= 0");
  Check(min_depth_m > 0, "min_depth_m", min_depth_m, "must be > 0");
  Check(max_depth_m > min_depth_m && max_depth_m <= 20, "max_depth_m", max_depth_m,
        "must be in (min_depth_m, 20]");
  Check(depth_sigma_per_m2 > 0, "depth_sigma_per_m2", depth_sigma_per_m2, "must be > 0");
  Check(pixel_sigma_px > 0, "pixel_sigma_px", pixel_sigma_px, "must be > 0");
  Check(track_window_px >= 5 && track_window_px <= 101, "track_window_px", track_window_px,
        "must be in [5, 101]");
  Check(track_levels >= 0 && track_levels <= 8, "track_levels", track_levels, "must be in [0, 8]");
  Check(track_ransac_px > 0, "track_ransac_px", track_ransac_px, "must be > 0");
  Check(max_icp_iterations >= 1 && max_icp_iterations <= 100, "max_icp_iterations",
        max_icp_iterations, "must be in [1, 100]");
  Check(max_correspondence_m > 0 && max_correspondence_m <= 1, "max_correspondence_m",
        max_correspondence_m, "must be in (0, 1]");
  Check(icp_stop_translation_m > 0, "icp_stop_translation_m", icp_stop_translation_m,
        "must be > 0");
  Check(icp_stop_rotation_rad > 0, "icp_stop_rotation_rad", icp_stop_rotation_rad, "must be > 0");
  Check(association_chi2 > 0, "association_chi2", association_chi2, "must be > 0");
  Check(new_feature_chi2 >= association_chi2, "new_feature_chi2", new_feature_chi2,
        "must be >= association_chi2");
  Check(min_features >= 3, "min_features", min_features, "must be >= 3");
  Check(min_correspondences >= 3, "min_correspondences", min_correspondences, "must be >= 3");
  Check(zero_velocity_max_sigma >= 0, "zero_velocity_max_sigma", zero_velocity_max_sigma,
        "must be >= 0");
  Check(max_model_features >= 100 && max_model_features <= 1000000, "max_model_features",
        max_model_features, "must be in [100, 1000000]");
  Check(model_process_noise_m >= 0, "model_process_noise_m", model_process_noise_m,
        "must be >= 0");
  Check(max_sightings_counted >= 1 && max_sightings_counted <= 100000, "max_sightings_counted",
        max_sightings_counted, "must be in [1, 100000]");
  Check(seconds_per_sighting > 0, "seconds_per_sighting", seconds_per_sighting, "must be > 0");
  Check(working_set_s >= 0, "working_set_s", working_set_s, "must be >= 0");
  Check(drift_m_per_s >= 0, "drift_m_per_s", drift_m_per_s, "must be >= 0");
  Check(restart_after_lost_frames >= 1 && restart_after_lost_frames <= 1000,
        "restart_after_lost_frames", restart_after_lost_frames, "must be in [1, 1000]");
  Check(velocity_window_s > 0, "velocity_window_s", velocity_window_s, "must be > 0");
  limits.Validate();
}

FeatureVo::FeatureVo(const FeatureVoOptions& options) : options_(options) {
  options_.Validate();
}

long FeatureVo::ModelFeaturesBornBefore(long frame) const {
  return std::count_if(model_.begin(), model_.end(),
                       [frame](const ModelFeature& m) { return m.birth_frame < frame; });
}

void FeatureVo::DoReset() {
  model_.clear();
  ClearIndex();
  frame_index_ = 0;
  have_pose_ = false;
  have_velocity_ = false;
  matched_births_.clear();
  lost_run_ = 0;
  recent_.clear();
  anchor_cov_.setZero();
  have_prev_ = false;
}

void FeatureVo::PushRecent(double now_s, const Eigen::Isometry3d& T) {
  recent_.push_back({now_s, T.translation()});
  while (recent_.size() > 2 && now_s - recent_[1].first >= options_.velocity_window_s) {
    recent_.erase(recent_.begin());
  }
}

Eigen::Vector3d FeatureVo::RecentVelocity() const {
  if (recent_.size() < 2 || recent_.back().first <= recent_.front().first) return Eigen::Vector3d::Zero();
  return (recent_.back().second - recent_.front().second) /
         (recent_.back().first - recent_.front().first);
}

void FeatureVo::Restart(const std::vector<Feature>& features, double now_s, VoResult* res) {
  const MotionLimits& l = options_.limits;
  const double gap_s = std::max(0.0, now_s - t_last_s_);
  Eigen::Vector3d v = RecentVelocity();
  if (v.norm() > l.max_speed_mps) v *= l.max_speed_mps / v.norm();
  Eigen::Isometry3d T = T_last_;
  T.translation() += v * std::min(gap_s, l.max_gap_s);
  // One sigma = the most a walker can move and turn in the gap (not capped: past max_gap_s the
  // uncertainty keeps growing even though the prediction stops).
  const double sp = l.translation_floor_m + l.max_speed_mps * gap_s;
  const double sr = std::min(l.rotation_floor_rad + l.max_turn_rate_rad_s * gap_s, M_PI);
  Eigen::Matrix<double, 6, 1> var;
  var << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  anchor_cov_ += Eigen::Matrix<double, 6, 6>(var.asDiagonal());
  res->restarted = true;
  res->reason = "restarted after " + std::to_string(lost_run_) + " lost frames";
  StartModel(features, T, now_s, res);
}

void FeatureVo::StartModel(const std::vector<Feature>& features, const Eigen::Isometry3d& T,
                           double now_s, VoResult* res) {
  model_.clear();
  ClearIndex();
  UpdateModel(features, T, std::vector<int>(features.size(), -1), now_s);
  KeepForTracking(features, T);
  matched_births_.clear();
  res->status = VoStatus::kOk;
  res->T_world_camera = T;
  res->covariance = anchor_cov_ + Eigen::Matrix<double, 6, 6>::Identity() * 1e-12;
  res->model_size = static_cast<int>(model_.size());
  res->inserted = inserted_;
  T_last_ = T;
  t_last_s_ = now_s;
  have_pose_ = true;
  have_velocity_ = false;  // the next frame starts from zero motion against the fresh model
  recent_.assign(1, {now_s, T.translation()});
  lost_run_ = 0;
  ++frame_index_;
}

// Corners, then each corner's 3-D point and covariance. The depth mixture over the 3x3 neighbourhood
// (weights 1 2 1 / 2 4 2 / 1 2 1 over the valid pixels) gives mean mu_z and variance
// sum w (sigma_z(z_k)^2 + z_k^2) - mu_z^2, large where the window straddles a depth edge; the point
// (u, v, mu_z) is then propagated through the pinhole model with pixel noise pixel_sigma_px.
std::vector<FeatureVo::Feature> FeatureVo::ExtractFeatures(const sensors::RgbdFrame& frame,
                                                         const Eigen::Isometry3d& depth_to_rgb) {
  const FeatureVoOptions& o = options_;
  const bool compensate = !depth_to_rgb.isApprox(Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d rgb_to_depth = depth_to_rgb.inverse();
  cv::cvtColor(frame.rgb, grey_, cv::COLOR_RGB2GRAY);
  cv::inRange(frame.depth_m, o.min_depth_m, o.max_depth_m, mask_);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey_, corners, o.max_features, o.corner_quality, o.min_corner_distance_px,
                          mask_, o.corner_block_size, false);
  // goodFeaturesToTrack's quality is relative to the frame's best corner, so on a blank wall the
  // image noise itself yields corners. Keep a corner only when the weaker eigenvalue of its
  // structure tensor (central differences over a 5x5 window) stands min_corner_snr^2 above what
  // noise of image_noise_sigma gives: each difference carries sigma^2 / 2, so N pixels give N
  // sigma^2 / 2 on the diagonal.
  constexpr int kR = 2;
  constexpr double kWindow = (2 * kR + 1) * (2 * kR + 1);
  const double noise_floor = kWindow * o.image_noise_sigma * o.image_noise_sigma / 2.0;
  const double min_eig = o.min_corner_snr * o.min_corner_snr * noise_floor;
  const sensors::CameraIntrinsics& k = frame.intrinsics;
  const int w = frame.depth_m.cols, h = frame.depth_m.rows;
  std::vector<Feature> out;
  out.reserve(corners.size());
  static constexpr double kW[3] = {1, 2, 1};
  for (const cv::Point2f& c : corners) {
    const int u = static_cast<int>(std::lround(c.x)), v = static_cast<int>(std::lround(c.y));
    if (u < kR + 1 || v < kR + 1 || u >= w - kR - 1 || v >= h - kR - 1) continue;
    double sxx = 0, syy = 0, sxy = 0;
    for (int y = v - kR; y <= v + kR; ++y) {
      const uint8_t* row = grey_.ptr<uint8_t>(y);
      const uint8_t* up = grey_.ptr<uint8_t>(y - 1);
      const uint8_t* down = grey_.ptr<uint8_t>(y + 1);
      for (int x = u - kR; x <= u + kR; ++x) {
        const double gx = 0.5 * (row[x + 1] - row[x - 1]);
        const double gy = 0.5 * (down[x] - up[x]);
        sxx += gx * gx;
        syy += gy * gy;
        sxy += gx * gy;
      }
    }
    const double lambda_min = 0.5 * (sxx + syy) - std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    if (lambda_min < min_eig) continue;
    // The depth mixture over the 3x3 window around (du, dv); false when no pixel reads.
    auto mixture = [&](int du, int dv, double* mz_out, double* var_out) {
      double sw = 0, mz = 0, mzz = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        const float* row = frame.depth_m.ptr<float>(dv + dy);
        for (int dx = -1; dx <= 1; ++dx) {
          const double z = row[du + dx];
          if (!(z >= o.min_depth_m && z <= o.max_depth_m)) continue;
          const double wk = kW[dx + 1] * kW[dy + 1];
          const double sz = o.depth_sigma_per_m2 * z * z;
          sw += wk;
          mz += wk * z;
          mzz += wk * (sz * sz + z * z);
        }
      }
      if (sw <= 0) return false;
      *mz_out = mz / sw;
      *var_out = std::max(mzz / sw - *mz_out * *mz_out, 0.0);
      return true;
    };
    double mz = 0, var_z = 0;
    if (!mixture(u, v, &mz, &var_z)) continue;
    double pu = u, pv = v;
    if (compensate) {
      // Where the corner's point was when the depth image was measured.
      const Eigen::Vector2d pd = k.Project(rgb_to_depth * k.Unproject(u, v, mz));
      const int du = static_cast<int>(std::lround(pd.x())), dv = static_cast<int>(std::lround(pd.y()));
      if (du < 1 || dv < 1 || du >= w - 1 || dv >= h - 1) continue;
      if (!mixture(du, dv, &mz, &var_z)) continue;
      pu = pd.x();
      pv = pd.y();
    }
    Feature f;
    f.px = c;
    f.p_camera = k.Unproject(pu, pv, mz);
    Eigen::Matrix3d j;
    j << mz / k.fx, 0, (pu - k.cx) / k.fx,  //
        0, mz / k.fy, (pv - k.cy) / k.fy,    //
        0, 0, 1;
    const double sp2 = o.pixel_sigma_px * o.pixel_sigma_px;
    f.cov_camera = j * Eigen::Vector3d(sp2, sp2, var_z).asDiagonal() * j.transpose();
    if (compensate) {
      f.p_camera = depth_to_rgb * f.p_camera;
      f.cov_camera = depth_to_rgb.linear() * f.cov_camera * depth_to_rgb.linear().transpose();
    }
    out.push_back(f);
  }
  return out;
}

void FeatureVo::ClearIndex() {
  tree_.reset();
  slot_model_.clear();
  unindexed_.clear();
  slots_alive_ = 0;
  drift_m_ = 0;
  for (ModelFeature& m : model_) m.slot = -1;
}

void FeatureVo::RebuildTree() {
  ClearIndex();
  ++index_rebuilds_;
  if (model_.empty()) return;
  tree_points_.create(static_cast<int>(model_.size()), 3, CV_32F);
  slot_model_.resize(model_.size());
  for (size_t i = 0; i < model_.size(); ++i) {
    float* r = tree_points_.ptr<float>(static_cast<int>(i));
    r[0] = static_cast<float>(model_[i].p_world.x());
    r[1] = static_cast<float>(model_[i].p_world.y());
    r[2] = static_cast<float>(model_[i].p_world.z());
    model_[i].slot = static_cast<int>(i);
    slot_model_[i] = static_cast<int>(i);
  }
  slots_alive_ = model_.size();
  tree_.reset(new KdTree(cvflann::Matrix<float>(tree_points_.ptr<float>(), model_.size(), 3)));
}

void FeatureVo::BuildIndex() {
  size_t out = 0;  // inserted since the build or moved out of the tree
  for (const ModelFeature& m : model_) out += m.slot < 0;
  const size_t dropped = slot_model_.size() - slots_alive_;
  if (!tree_ || out > kMaxUnindexed ||
      static_cast<double>(dropped) > kMaxDroppedFraction * slot_model_.size()) {
    RebuildTree();
  }
  current_.resize(3 * model_.size());
  unindexed_.clear();
  for (size_t i = 0; i < model_.size(); ++i) {
    for (int k = 0; k < 3; ++k) current_[3 * i + k] = static_cast<float>(model_[i].p_world(k));
    if (model_[i].slot < 0) unindexed_.push_back(static_cast<int>(i));
  }
}

void FeatureVo::NearestModel(const std::vector<Eigen::Vector3d>& points_world, double max_dist_m,
                             std::vector<int>* index) {
  index->assign(points_world.size(), -1);
  const float max_d2 = static_cast<float>(max_dist_m * max_dist_m);
  for (size_t i = 0; i < points_world.size(); ++i) {
    const float q[3] = {static_cast<float>(points_world[i].x()),
                        static_cast<float>(points_world[i].y()),
                        static_cast<float>(points_world[i].z())};
    NearestNow nearest(q, current_, max_d2);
    nearest.Scan(unindexed_);  // first: a bound from them narrows the tree's search
    if (tree_) nearest.Search(tree_->index, tree_->search, slot_model_, drift_m_);
    (*index)[i] = nearest.best();
  }
}

std::vector<int> FeatureVo::NearestModelFeatures(const std::vector<Eigen::Vector3d>& points_world,
                                                 double max_dist_m) {
  BuildIndex();
  std::vector<int> index;
  NearestModel(points_world, max_dist_m, &index);
  return index;
}

// Two phases share the iteration budget. Coarse: nearest neighbours within max_correspondence_m, which
// bounds the prediction's error (a constant-velocity guess is off by the change of velocity over one
// frame: walking accelerations of a few m/s^2 move it by millimetres, a turn's onset at 2 m depth by
// centimetres), and a closed-form rigid fit weighted by each pair's mean variance. Fine, once the
// coarse phase has settled: pairs must also pass the chi-square gate on their joint covariance, and
// each step is a Gauss-Newton step on sum e^T C^-1 e with the full 3x3 covariances (the Kinect's
// axial noise is many times its lateral noise, so the full matrices matter), over the perturbation
// R = exp(d_theta) R, c = c + d_p of the camera's orientation and centre c.
bool FeatureVo::Align(const std::vector<Feature>& features, Eigen::Isometry3d* T,
                      std::vector<int>* pairs, Eigen::Matrix<double, 6, 6>* covariance,
                      std::string* reason) {
  const FeatureVoOptions& o = options_;
  const size_t n = features.size();
  std::vector<Eigen::Vector3d> q(n), a, b;
  std::vector<double> w;
  std::vector<int> nn;
  auto too_few = [&](int used) {
    *reason = "too few correspondences: " + std::to_string(used) + " < " +
              std::to_string(o.min_correspondences);
    return false;
  };
  int it = 0;
  for (; it < o.max_icp_iterations; ++it) {
    for (size_t i = 0; i < n; ++i) q[i] = *T * features[i].p_camera;
    NearestModel(q, o.max_correspondence_m, &nn);
    a.clear();
    b.clear();
    w.clear();
    const Eigen::Matrix3d r = T->linear();
    for (size_t i = 0; i < n; ++i) {
      if (nn[i] < 0) continue;
      const ModelFeature& m = model_[nn[i]];
      const Eigen::Matrix3d c = r * features[i].cov_camera * r.transpose() + m.cov_world;
      a.push_back(features[i].p_camera);
      b.push_back(m.p_world);
      w.push_back(3.0 / c.trace());
    }
    if (static_cast<int>(a.size()) < o.min_correspondences) return too_few(static_cast<int>(a.size()));
    const Eigen::Isometry3d next = WeightedRigidFit(a, b, w);
    const Eigen::Isometry3d step = T->inverse() * next;
    *T = next;
    if (step.translation().norm() < o.icp_stop_translation_m &&
        RotationAngle(step.linear()) < o.icp_stop_rotation_rad) {
      ++it;
      break;
    }
    if (it + 1 >= o.max_icp_iterations / 2) {
      ++it;
      break;
    }
  }
  // Fine phase; its last pass (settled or out of budget) gives the final pairs and the covariance.
  Eigen::Matrix<double, 6, 6> hessian;
  int used = 0;
  double chi2 = 0;
  for (bool last = false; !last; ++it) {
    last = it + 1 >= o.max_icp_iterations;
    for (size_t i = 0; i < n; ++i) q[i] = *T * features[i].p_camera;
    NearestModel(q, o.max_correspondence_m, &nn);
    pairs->assign(n, -1);
    hessian.setZero();
    Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
    used = 0;
    chi2 = 0;
    const Eigen::Matrix3d r = T->linear();
    const Eigen::Vector3d centre = T->translation();
    for (size_t i = 0; i < n; ++i) {
      if (nn[i] < 0) continue;
      const ModelFeature& m = model_[nn[i]];
      const Eigen::Matrix3d c = r * features[i].cov_camera * r.transpose() + m.cov_world;
      const Eigen::Matrix3d info = c.inverse();
      const Eigen::Vector3d e = q[i] - m.p_world;
      const Eigen::Vector3d info_e = info * e;
      // The gate allows for the odometry's drift since the feature was last seen, so that a view
      // seen again after a while re-matches (and pulls the pose back to) its old features.
      const double drift_m = o.drift_m_per_s * std::max(0.0, now_s_ - m.last_seen_s);
      const double di = drift_m > 0 ? e.dot((c + Eigen::Matrix3d::Identity() * (drift_m * drift_m)).ldlt().solve(e))
                                     : e.dot(info_e);
      if (di > o.association_chi2) {
        if (di < o.new_feature_chi2) (*pairs)[i] = kAmbiguous;
        continue;
      }
      (*pairs)[i] = nn[i];
      ++used;
      chi2 += e.dot(info_e);
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() = Eigen::Matrix3d::Identity();
      j.rightCols<3>() = -Skew(q[i] - centre);
      hessian += j.transpose() * info * j;
      gradient += j.transpose() * info_e;
    }
    if (used < o.min_correspondences) return too_few(used);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(hessian);
    if (eig.eigenvalues()(0) <= 1e-9 * eig.eigenvalues()(5)) {
      *reason = "degenerate geometry: the features do not fix all six degrees of freedom";
      return false;
    }
    if (last) break;
    const Eigen::Matrix<double, 6, 1> delta = -hessian.ldlt().solve(gradient);
    const Eigen::Vector3d dtheta = delta.tail<3>();
    Eigen::Isometry3d next = *T;
    if (dtheta.norm() > 0) {
      next.linear() = Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix() * r;
    }
    next.translation() = centre + delta.head<3>();
    *T = next;
    // One more pass at the settled pose gives pairs and covariance that belong to it.
    if (delta.head<3>().norm() < o.icp_stop_translation_m && dtheta.norm() < o.icp_stop_rotation_rad) {
      last = false;
      it = std::max(it, o.max_icp_iterations - 2);
    }
  }
  const double dof = std::max(1, 3 * used - 6);
  *covariance = hessian.inverse() * std::max(1.0, chi2 / dof);
  return true;
}

void FeatureVo::UpdateModel(const std::vector<Feature>& features, const Eigen::Isometry3d& T,
                            const std::vector<int>& pairs, double now_s) {
  const FeatureVoOptions& o = options_;
  const Eigen::Matrix3d r = T.linear();
  const Eigen::Matrix3d q =
      Eigen::Matrix3d::Identity() * (o.model_process_noise_m * o.model_process_noise_m);
  matched_births_.clear();
  inserted_ = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    const Eigen::Vector3d z = T * features[i].p_camera;
    const Eigen::Matrix3d rz = r * features[i].cov_camera * r.transpose();
    if (pairs[i] >= 0) {
      ModelFeature& m = model_[pairs[i]];
      const Eigen::Matrix3d p = m.cov_world + q;
      const Eigen::Matrix3d gain = p * (p + rz).inverse();
      m.p_world += gain * (z - m.p_world);
      m.cov_world = (Eigen::Matrix3d::Identity() - gain) * p;
      m.cov_world = 0.5 * (m.cov_world + m.cov_world.transpose());
      if (m.slot >= 0) {
        // How far it now is from where the big tree holds it (in the tree's floats).
        const float* at = tree_points_.ptr<float>(m.slot);
        const double moved_m = (m.p_world.cast<float>() - Eigen::Vector3f(at[0], at[1], at[2]))
                                   .cast<double>()
                                   .norm();
        if (moved_m > kMaxDriftM) {
          // Further than the tree's bound allows: it leaves the tree for the features checked
          // one by one.
          slot_model_[m.slot] = -1;
          --slots_alive_;
          m.slot = -1;
        } else {
          drift_m_ = std::max(drift_m_, moved_m);
        }
      }
      ++m.sightings;
      m.last_seen_s = now_s;
      matched_births_.push_back(m.birth_frame);
    } else if (pairs[i] != kAmbiguous) {
      ++inserted_;
      ModelFeature m;
      m.p_world = z;
      m.cov_world = rz;
      m.birth_frame = frame_index_;
      m.last_seen_s = now_s;
      model_.push_back(m);
    }
  }
  Evict(now_s);
}

void FeatureVo::Evict(double now_s) {
  const FeatureVoOptions& o = options_;
  const size_t cap = static_cast<size_t>(o.max_model_features);
  if (model_.size() <= cap) return;
  std::vector<std::pair<double, size_t>> score(model_.size());
  for (size_t i = 0; i < model_.size(); ++i) {
    const ModelFeature& m = model_[i];
    const double age_s = now_s - m.last_seen_s;
    // The working set (seen within working_set_s) goes only when nothing older is left to drop.
    score[i] = {std::min(m.sightings, o.max_sightings_counted) - age_s / o.seconds_per_sighting +
                    (age_s < o.working_set_s ? 1e9 : 0.0),
                i};
  }
  const size_t drop = model_.size() - cap;
  std::nth_element(score.begin(), score.begin() + drop, score.end());
  std::vector<char> gone(model_.size(), 0);
  for (size_t k = 0; k < drop; ++k) gone[score[k].second] = 1;
  size_t out = 0;
  for (size_t i = 0; i < model_.size(); ++i) {
    if (!gone[i]) {
      model_[out++] = model_[i];
    } else if (model_[i].slot >= 0) {
      --slots_alive_;  // a tombstone in the big tree until its rebuild
    }
  }
  model_.resize(out);
  // The survivors moved down: the tree's slots map to their new places.
  std::fill(slot_model_.begin(), slot_model_.end(), -1);
  for (size_t i = 0; i < model_.size(); ++i) {
    if (model_[i].slot >= 0) slot_model_[model_[i].slot] = static_cast<int>(i);
  }
}

void FeatureVo::KeepForTracking(const std::vector<Feature>& features, const Eigen::Isometry3d& T) {
  const FeatureVoOptions& o = options_;
  if (!o.track_corners) return;
  cv::swap(prev_grey_, grey_);
  kept_.clear();
  for (const Feature& f : features) {
    kept_.push_back({f.px, T * f.p_camera, T.linear() * f.cov_camera * T.linear().transpose()});
  }
  // Then the corners still tracked from before that no feature duplicates: a view losing its depth
  // (a wall coming nearer than the sensor reads) keeps the corners it had while they are seen.
  if (!tracked_.empty()) {
    taken_.create(prev_grey_.size(), CV_8U);
    taken_.setTo(0);
    const int r = std::max(1, static_cast<int>(o.min_corner_distance_px));
    for (const Feature& f : features) cv::circle(taken_, f.px, r, cv::Scalar(255), cv::FILLED);
    const size_t cap = 2 * static_cast<size_t>(o.max_features);
    for (const Corner& c : tracked_) {
      if (kept_.size() >= cap) break;
      const cv::Point p(cvRound(c.px.x), cvRound(c.px.y));
      if (p.x < 0 || p.y < 0 || p.x >= taken_.cols || p.y >= taken_.rows || taken_.at<uchar>(p)) continue;
      kept_.push_back(c);
    }
    tracked_.clear();
  }
  have_prev_ = true;
}

bool FeatureVo::TrackedGuess(const sensors::CameraIntrinsics& k, Eigen::Isometry3d* T,
                             Eigen::Matrix<double, 6, 6>* covariance, int* inliers_out) {
  const FeatureVoOptions& o = options_;
  tracked_.clear();
  if (!o.track_corners || !have_prev_ || prev_grey_.size() != grey_.size()) return false;
  const double px_scale = grey_.cols / 640.0;
  const int win = std::max(5, static_cast<int>(std::lround(o.track_window_px * px_scale)) | 1);
  std::vector<cv::Point2f> prev_px, next;
  prev_px.reserve(kept_.size());
  for (const Corner& c : kept_) prev_px.push_back(c.px);
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev_grey_, grey_, prev_px, next, status, err, cv::Size(win, win),
                           o.track_levels);
  // The points in the last pose's camera frame (a frame near the solution keeps PnP well conditioned).
  const Eigen::Isometry3d to_last = T_last_.inverse();
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::vector<size_t> source;
  for (size_t i = 0; i < next.size(); ++i) {
    if (!status[i]) continue;
    const Eigen::Vector3d p = to_last * kept_[i].world;
    object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    image.push_back(next[i]);
    source.push_back(i);
  }
  if (static_cast<int>(object.size()) < o.min_correspondences) return false;
  const cv::Matx33d camera(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  // cv::solvePnPRansac draws its samples from cv::theRNG(): pin it, for the same poses every run.
  cv::theRNG().state = 0x5eed;
  const double ransac_px = o.track_ransac_px * px_scale;
  if (!cv::solvePnPRansac(object, image, camera, cv::noArray(), rvec, tvec, false, 100,
                          static_cast<float>(ransac_px), 0.99, inliers)) {
    return false;
  }
  if (static_cast<int>(inliers.size()) < o.min_correspondences) return false;
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  // [r | t] maps points in the last pose's camera frame into this frame's camera.
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.linear()(i, j) = r(i, j);
    m.translation()(i) = tvec.at<double>(i);
  }
  *T = T_last_ * m.inverse();
  *inliers_out = static_cast<int>(inliers.size());
  for (int idx : inliers) tracked_.push_back({image[idx], kept_[source[idx]].world, kept_[source[idx]].cov});
  // The covariance: Gauss-Newton on the reprojection error over the perturbation R = exp(d_theta) R,
  // c = c + d_p of the camera (as in Align): a camera point x = R^T (w - c) moves by
  // -R^T d_p + R^T [w - c]x d_theta.
  const Eigen::Matrix3d rt = T->linear().transpose();
  const Eigen::Vector3d centre = T->translation();
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  double chi2 = 0;
  const double s2 = o.pixel_sigma_px * o.pixel_sigma_px;
  for (const Corner& c : tracked_) {
    const Eigen::Vector3d x = rt * (c.world - centre);
    if (x.z() <= 0) continue;
    Eigen::Matrix<double, 2, 3> p;
    p << k.fx / x.z(), 0, -k.fx * x.x() / (x.z() * x.z()),  //
        0, k.fy / x.z(), -k.fy * x.y() / (x.z() * x.z());
    Eigen::Matrix<double, 3, 6> dx;
    dx.leftCols<3>() = -rt;
    dx.rightCols<3>() = rt * Skew(c.world - centre);
    const Eigen::Matrix<double, 2, 6> j = p * dx;
    // The pixel's noise and the world point's own uncertainty seen in the image.
    const Eigen::Matrix2d info =
        (p * rt * c.cov * rt.transpose() * p.transpose() + Eigen::Matrix2d::Identity() * s2).inverse();
    const Eigen::Vector2d e = k.Project(x) - Eigen::Vector2d(c.px.x, c.px.y);
    h += j.transpose() * info * j;
    chi2 += e.dot(info * e);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
  if (eig.eigenvalues()(0) <= 1e-9 * eig.eigenvalues()(5)) return false;
  const double dof = std::max(1, 2 * static_cast<int>(tracked_.size()) - 6);
  *covariance = h.inverse() * std::max(1.0, chi2 / dof);
  return true;
}

VoResult FeatureVo::DoTrack(const sensors::RgbdFrame& frame) {
  const FeatureVoOptions& o = options_;
  VoResult res;
  const double now_s = frame.timestamp.count() * 1e-9;
  now_s_ = now_s;
  auto t0 = Clock::now();
  // A depth image measured at another time than the RGB image: its points moved by the predicted
  // motion over the offset (zero when no velocity is known).
  Eigen::Isometry3d depth_to_rgb = Eigen::Isometry3d::Identity();
  if (frame.depth_timestamp && have_velocity_ && last_motion_dt_s_ > 0) {
    const double offset_s = (*frame.depth_timestamp - frame.timestamp).count() * 1e-9;
    // The camera at depth time in the camera frame at RGB time.
    depth_to_rgb = ScaleMotion(last_motion_, std::clamp(offset_s / last_motion_dt_s_, -1.0, 1.0));
  }
  const std::vector<Feature> features = ExtractFeatures(frame, depth_to_rgb);
  res.ms.features_ms = MsSince(t0);
  res.features = static_cast<int>(features.size());
  res.T_world_camera = have_pose_ ? T_last_ : start_pose();
  auto lost = [&](const std::string& why) {
    res.status = VoStatus::kLost;
    res.reason = why;
    res.model_size = static_cast<int>(model_.size());
    have_velocity_ = false;  // the next frame starts from a zero-motion guess
    ++lost_run_;
    ++frame_index_;
    return res;
  };
  // After a run of losses the old model may no longer line up with any prediction: restart.
  auto lost_or_restart = [&](const std::string& why) {
    if (lost_run_ < o.restart_after_lost_frames) return lost(why);
    const auto t_restart = Clock::now();
    Restart(features, now_s, &res);
    res.ms.update_ms = MsSince(t_restart);
    return res;
  };
  const std::string too_few = "too few features: " + std::to_string(res.features) + " < " +
                              std::to_string(o.min_features);
  if (!have_pose_) {
    if (res.features < o.min_features) return lost(too_few);
    // The first frame defines the model.
    t0 = Clock::now();
    StartModel(features, start_pose(), now_s, &res);
    res.ms.update_ms = MsSince(t0);
    return res;
  }
  const double dt = now_s - t_last_s_;
  // The pose from the kept corners tracked into this image, computed once, when first needed.
  int tracked_state = 0;  // 0 not tried, 1 have it, -1 failed
  Eigen::Isometry3d tracked;
  Eigen::Matrix<double, 6, 6> tracked_cov;
  int tracked_inliers = 0;
  auto have_tracked = [&]() {
    if (tracked_state == 0) {
      const auto t_track = Clock::now();
      tracked_state = TrackedGuess(frame.intrinsics, &tracked, &tracked_cov, &tracked_inliers) &&
                              o.limits.Check(T_last_, tracked, dt).empty()
                          ? 1
                          : -1;
      res.ms.track_ms = MsSince(t_track);
    }
    return tracked_state > 0;
  };
  Eigen::Isometry3d T;
  std::vector<int> pairs;
  std::string why = too_few;
  bool aligned = false;
  if (res.features >= o.min_features) {
    t0 = Clock::now();
    BuildIndex();
    res.ms.index_ms = MsSince(t0);
    Eigen::Isometry3d guess = T_last_;
    bool moved_guess = false;
    if (have_velocity_ && last_motion_dt_s_ > 0) {
      guess = T_last_ * ScaleMotion(last_motion_, std::clamp(dt / last_motion_dt_s_, 0.0, 3.0));
      moved_guess = true;
    } else if (lost_run_ > 0) {
      // After a loss the walker most likely walked on: the mean recent velocity over the gap.
      guess.translation() += RecentVelocity() * std::min(dt, o.limits.max_gap_s);
      moved_guess = true;
    }
    // Alignment from a start pose; a result the motion limits reject counts as a failure.
    auto align_from = [&](const Eigen::Isometry3d& start) {
      const auto t_icp = Clock::now();
      T = start;
      bool ok = Align(features, &T, &pairs, &res.covariance, &why);
      if (ok) {
        why = o.limits.Check(T_last_, T, dt);
        ok = why.empty();
      }
      res.ms.icp_ms += MsSince(t_icp);
      return ok;
    };
    aligned = align_from(guess);
    // The motion changed abruptly (a turn began or ended, the walker stopped): from the pose the
    // tracked corners give, else (not after a run of losses: the walker moved on while the pose
    // was held, and ICP from it can settle on a wrong part of the model) from zero motion.
    if (!aligned && have_tracked()) aligned = align_from(tracked);
    if (!aligned && moved_guess && lost_run_ < o.restart_after_lost_frames) {
      aligned = align_from(T_last_);
    }
  }
  if (!aligned) {
    // Too few features (the depth gone: a wall nearer than the sensor reads) or none that line
    // up with the model (a view it does not hold): while the image still shows corners whose
    // world points are known, they give the pose, and this frame's features join the model there.
    if (!have_tracked()) return res.features < o.min_features ? lost(why) : lost_or_restart(why);
    res.tracked_only = true;
    res.reason = why + "; pose from " + std::to_string(tracked_inliers) + " tracked corners";
    res.correspondences = tracked_inliers;
    T = tracked;
    res.covariance = tracked_cov;
    // A view the model does not hold joins it; the few features of a dropout do not (a pose from
    // a handful of near corners is the weakest kind: when the depth comes back, the model the
    // frames then align to should be the one built from aligned frames).
    pairs.assign(features.size(), res.features >= o.min_features ? -1 : kAmbiguous);
  } else {
    res.correspondences =
        static_cast<int>(std::count_if(pairs.begin(), pairs.end(), [](int p) { return p >= 0; }));
  }

  // Zero velocity: how far the motion since the last good frame moves the matched features, in
  // units of their own noise.
  if (o.zero_velocity_max_sigma > 0 && !res.tracked_only) {
    const Eigen::Isometry3d delta = T_last_ * T.inverse();  // maps this frame's world points to last's
    const Eigen::Matrix3d r = T.linear();
    double sum = 0;
    for (size_t i = 0; i < features.size(); ++i) {
      if (pairs[i] < 0) continue;
      const Eigen::Vector3d p = T * features[i].p_camera;
      const Eigen::Vector3d e = delta * p - p;
      const Eigen::Matrix3d c = r * features[i].cov_camera * r.transpose();
      sum += e.dot(c.ldlt().solve(e));
    }
    if (std::sqrt(sum / res.correspondences) < o.zero_velocity_max_sigma) {
      res.stationary = true;
      T = T_last_;
    }
  }

  t0 = Clock::now();
  UpdateModel(features, T, pairs, now_s);
  KeepForTracking(features, T);
  res.ms.update_ms = MsSince(t0);
  if (res.stationary) {
    have_velocity_ = false;
  } else {
    last_motion_ = T_last_.inverse() * T;
    last_motion_dt_s_ = dt;
    have_velocity_ = dt > 0;
  }
  T_last_ = T;
  t_last_s_ = now_s;
  lost_run_ = 0;
  PushRecent(now_s, T);
  res.covariance += anchor_cov_;
  res.status = VoStatus::kOk;
  res.T_world_camera = T;
  res.model_size = static_cast<int>(model_.size());
  res.inserted = inserted_;
  ++frame_index_;
  return res;
}

}  // namespace navstack
