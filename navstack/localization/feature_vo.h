// Our visual odometry: sparse features aligned to a persistent feature model (Dryanovski, Valenti and
// Xiao, "Fast visual odometry and mapping from RGB-D data", ICRA 2013).
//
// Per frame:
//  1. Shi-Tomasi corners (cv::goodFeaturesToTrack) on the grey image where the depth is in range,
//     spread by a minimum distance; each gets a 3-D point and covariance from a Gaussian mixture over
//     its 3x3 depth neighbourhood (weights 1-2-1 x 1-2-1), each pixel's own covariance from the
//     pixel noise and the axial noise sigma_z = depth_sigma_per_m2 * z^2 (1.425e-3 for a Kinect);
//     at a depth edge the mixture spreads along the ray, so edge points weigh little. When the
//     frame's depth was measured at another time than its RGB image (depth_timestamp: a TUM log
//     pairs them up to 20 ms apart), each point is moved to the RGB time by the constant-velocity
//     motion over the offset (depth read where the point was at depth time).
//  2. ICP against the model (3-D points in the world frame, searched with FLANN's single kd-tree;
//     see "The index" below): start from a constant-velocity prediction (after a lost frame the mean
//     recent velocity over the gap, after a stationary frame zero motion, and again from zero motion
//     when the first try fails), nearest neighbours within max_correspondence_m, weighted closed-form rigid
//     fit (Eigen SVD) per iteration, then iterations gated by the Mahalanobis distance of each pair.
//     When ICP from the prediction fails (a turn's onset moves points at 2 m beyond the coarse
//     gate), it starts again from the pose the last frame's corners give once tracked into this
//     image (pyramidal Lucas-Kanade, then PnP with RANSAC on their world points), then from zero
//     motion.
//  3. Zero velocity: when the frame's motion moves its matched features by less than
//     zero_velocity_max_sigma of their own noise (RMS of the Mahalanobis distances), the pose is held.
//  4. Kalman update of every model feature a frame feature falls within the association gate of, the
//     rest inserted as new features; beyond max_model_features the least-seen are dropped (score =
//     times seen, capped, minus seconds since last seen / seconds_per_sighting; features of the
//     last working_set_s go last), so a view the walker comes back to after a while still holds the
//     features it was first mapped with (the paper drops the oldest, which forgets them).
// Tracked only: a frame with too few features with depth (a wall nearer than the Kinect's 0.8 m)
// or none that align, whose image still shows corners with known world points (the last frame's,
// and those tracked into it before), takes the pose PnP gives from them (covariance from the
// reprojection, each corner weighted by its pixel noise and its world point's covariance); its
// features join the model there. Status ok, tracked_only set, the reason says why.
// Lost: too few features with depth, too few correspondences, or a motion MotionLimits rejects, and
// no tracked pose; the model is then not touched.
// Recovery: after restart_after_lost_frames consecutive lost frames, the first frame with enough
// features that still does not align to the model (the walker kept moving while the pose was held,
// so the model no longer lines up with any prediction) restarts tracking: the old model is dropped
// and a fresh one is built from this frame's features at the best pose available, the last good
// pose moved on at the mean velocity of the last velocity_window_s of good frames over the gap
// (the gap capped at limits.max_gap_s, the speed at limits.max_speed_mps; the orientation is held,
// since a walker's turn rate does not persist). That frame is ok with restarted = true, the reason
// "restarted after N lost frames" and a covariance inflated by what a walker can move and turn in
// the gap (MotionLimits' bound as one sigma); every later frame keeps that inflation, since the new
// model is anchored no better than that.
// The index: FLANN's single kd-tree over the model is not rebuilt each frame (at the model's bound of
// 4000 features the rebuild alone grew a frame's cost by about 10 % over a long run). It holds the
// model as it was at its last build, in single precision, each slot mapped to the model feature it
// now is (-1: dropped since, a tombstone). A Kalman update moves a feature: while it stays within
// 5 mm of where the tree holds it, the search bound widens by the largest such move (whatever is now
// within d of a query was within d plus that at the build); a feature moved further leaves the tree.
// Those that left and those inserted since the build are checked one by one. A query takes, of what
// the tree reports within the widened bound and of those checked one by one, the nearest by current
// positions: the model feature a kd-tree freshly built over the current model gives (vo_test checks
// it over a long run with insertions and drops; a tie, two features at the same single-precision
// distance, goes to the lower model index). The tree is rebuilt when more than 32 features are checked
// one by one or a quarter of its slots are tombstones: with the model at its bound, every few frames.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "navstack/localization/visual_odometry.h"

namespace navstack {

struct FeatureVoOptions {
  // Features.
  int max_features = 300;               // corners per frame, [10, 5000]
  double corner_quality = 0.01;         // goodFeaturesToTrack's qualityLevel, (0, 1)
  double min_corner_distance_px = 10;   // spread over the image, >= 1
  int corner_block_size = 3;            // [3, 15]
  // A corner must stand out of the camera's own image noise (blank walls give none): the weaker
  // structure-tensor eigenvalue at least min_corner_snr^2 times what noise alone gives.
  double image_noise_sigma = 2.0;       // grey levels, (0, 50] (Kinect v1 RGB: 1-3)
  double min_corner_snr = 4.0;          // >= 0 (0 keeps every corner)
  double min_depth_m = 0.4;             // Kinect v1 reads nothing nearer
  double max_depth_m = 5.0;             // beyond it sigma_z exceeds 3.5 cm: (min_depth_m, 20]
  double depth_sigma_per_m2 = 1.425e-3; // axial sigma_z = k z^2 (Kinect, Khoshelham 2012), > 0
  double pixel_sigma_px = 0.5;          // corner position noise, > 0
  // Motion guess from the last good frame's corners tracked into this image (pyramidal Lucas-Kanade),
  // their 3-D points and the tracked pixels giving the motion by PnP with RANSAC: a turn's onset
  // moves points at 2 m by more than the ICP's coarse gate, which no constant-velocity guess foresees.
  bool track_corners = true;
  int track_window_px = 21;             // Lucas-Kanade window at 640 px width, scaled, [5, 101]
  int track_levels = 3;                 // pyramid levels above the image, [0, 8]
  double track_ransac_px = 2.0;         // PnP inlier reprojection error at 640 px width, scaled, > 0
  // Alignment.
  int max_icp_iterations = 15;          // [1, 100]
  double max_correspondence_m = 0.15;   // coarse gate: prediction error bound (see .cc), (0, 1]
  double icp_stop_translation_m = 1e-4; // converged when an iteration moves less, > 0
  double icp_stop_rotation_rad = 1e-4;  // > 0
  // Mahalanobis gate of a pair (feature, model feature): chi-square, 3 dof, 99 %.
  double association_chi2 = 11.34;      // > 0
  // A feature becomes a new model feature only when its nearest model feature is beyond this
  // (4 x the gate: ~6.7 sigma); in between it is left out, so the model holds few duplicates.
  double new_feature_chi2 = 45.0;       // >= association_chi2
  // The association gate of a model feature unseen for t seconds widens by drift_m_per_s * t (as a
  // sigma): the drift bound, 1 % of the distance, at a 1.2 m/s walk.
  double drift_m_per_s = 0.012;         // >= 0
  int min_features = 30;                // fewer features with depth: lost, >= 3
  int min_correspondences = 15;         // fewer pairs: lost, >= 3
  // Zero velocity: RMS Mahalanobis displacement of the matched features below this holds the pose.
  double zero_velocity_max_sigma = 0.5; // >= 0 (0 disables)
  // Model.
  int max_model_features = 4000;        // [100, 1000000]
  double model_process_noise_m = 0.001; // added to a model feature's sigma at each update, >= 0
  int max_sightings_counted = 30;       // [1, 100000]
  double seconds_per_sighting = 2.0;    // eviction score, > 0
  // Features seen within this long are the current view's working set: dropped only when every
  // older one is gone (else a full model of well-seen old features would starve a fast turn).
  double working_set_s = 1.0;           // >= 0
  // Recovery (see above).
  int restart_after_lost_frames = 3;    // [1, 1000]
  double velocity_window_s = 0.5;       // mean velocity of good poses over this long, > 0
  MotionLimits limits;
  void Validate() const;  // throws wf::InputError naming the field, e.g. "vo.max_features = 0: ..."
};

class FeatureVo : public VisualOdometry {
 public:
  explicit FeatureVo(const FeatureVoOptions& options = {});
  VoMethod method() const override { return VoMethod::kWayfinder; }

  // Introspection for tests and the benchmark. Index of the frame (0-based, since Reset) at which each
  // model feature matched by the last ok frame was inserted.
  const std::vector<long>& last_matched_birth_frames() const { return matched_births_; }
  size_t model_size() const { return model_.size(); }
  // Model features inserted before frame `frame` (0-based, since Reset) that are still held.
  long ModelFeaturesBornBefore(long frame) const;
  const FeatureVoOptions& options() const { return options_; }
  // The model feature nearest each point (world frame) that is within max_dist_m, -1 where none, by
  // the index as it stands (brought up to date first, as before each frame's alignment); distances
  // are in single precision, as the index holds them. With model_position, for tests.
  std::vector<int> NearestModelFeatures(const std::vector<Eigen::Vector3d>& points_world,
                                        double max_dist_m);
  const Eigen::Vector3d& model_position(size_t i) const { return model_[i].p_world; }
  // Full kd-tree builds since construction (the first frame's included).
  long index_rebuilds() const { return index_rebuilds_; }

 private:
  struct Feature {
    cv::Point2f px;  // the corner in the RGB image
    Eigen::Vector3d p_camera;
    Eigen::Matrix3d cov_camera;
  };
  struct ModelFeature {
    Eigen::Vector3d p_world;
    Eigen::Matrix3d cov_world;
    int sightings = 1;
    long birth_frame = 0;
    double last_seen_s = 0;
    int slot = -1;  // its slot in the kd-tree; -1 when inserted since the build or moved out of it
  };

  void DoReset() override;
  VoResult DoTrack(const sensors::RgbdFrame& frame) override;

  std::vector<Feature> ExtractFeatures(const sensors::RgbdFrame& frame,
                                       const Eigen::Isometry3d& depth_to_rgb);
  // Brings the index up to date with the model (see "The index"), rebuilding the kd-tree when it
  // has gone stale.
  void BuildIndex();
  void RebuildTree();
  void ClearIndex();
  // Nearest model feature of each point (world frame); -1 when none within `max_dist_m`. Needs
  // BuildIndex since the model last changed its size.
  void NearestModel(const std::vector<Eigen::Vector3d>& points_world, double max_dist_m,
                    std::vector<int>* index);
  // ICP from `T_guess`; false with a reason when it fails. Fills the final pairs (-1 = none).
  bool Align(const std::vector<Feature>& features, Eigen::Isometry3d* T, std::vector<int>* pairs,
             Eigen::Matrix<double, 6, 6>* covariance, std::string* reason);
  void UpdateModel(const std::vector<Feature>& features, const Eigen::Isometry3d& T,
                   const std::vector<int>& pairs, double now_s);
  void Evict(double now_s);
  // The camera pose from the kept corners tracked into grey_ (see track_corners); false when
  // none are kept or too few agree. With `covariance`, also the pose's covariance from the
  // inliers' reprojection, each weighted by its pixel noise and its world point's covariance.
  bool TrackedGuess(const sensors::CameraIntrinsics& k, Eigen::Isometry3d* T,
                    Eigen::Matrix<double, 6, 6>* covariance, int* inliers);
  // Keeps this frame's corners (at pose T) and the last TrackedGuess's inliers for the next frame.
  void KeepForTracking(const std::vector<Feature>& features, const Eigen::Isometry3d& T);

  FeatureVoOptions options_;
  std::vector<ModelFeature> model_;
  struct KdTree;
  struct KdTreeDeleter {
    void operator()(KdTree* tree) const;
  };
  // The kd-tree: the model at its last build (tree_points_, slots x 3 CV_32F), slot_model_[slot] the
  // model feature it now is (-1: dropped or moved out), drift_m_ the most one still in it has moved.
  cv::Mat tree_points_;
  std::unique_ptr<KdTree, KdTreeDeleter> tree_;
  std::vector<int> slot_model_;
  size_t slots_alive_ = 0;
  double drift_m_ = 0;
  std::vector<int> unindexed_;  // model features not in the tree (model indices), as of BuildIndex
  std::vector<float> current_;  // every model feature's point, 3 floats each, as of BuildIndex
  long index_rebuilds_ = 0;
  // A fresh model of this frame's features at pose T (the first frame, a restart); fills res's
  // status, pose, covariance (anchor_cov_) and model counts.
  void StartModel(const std::vector<Feature>& features, const Eigen::Isometry3d& T, double now_s,
                  VoResult* res);
  // Restart from the predicted pose after a loss (see above); fills res.
  void Restart(const std::vector<Feature>& features, double now_s, VoResult* res);
  // Adds a good pose to recent_, dropping those older than velocity_window_s.
  void PushRecent(double now_s, const Eigen::Isometry3d& T);
  // Mean world-frame velocity of the camera centre over the good poses held in recent_.
  Eigen::Vector3d RecentVelocity() const;

  long frame_index_ = 0;
  int lost_run_ = 0;  // consecutive lost frames since the last good one
  // Good poses of the last velocity_window_s (time s, camera centre), oldest first.
  std::vector<std::pair<double, Eigen::Vector3d>> recent_;
  // Added to every ok frame's covariance: how well the model itself is anchored (zero until a
  // restart, then what the walker could move in the gap).
  Eigen::Matrix<double, 6, 6> anchor_cov_ = Eigen::Matrix<double, 6, 6>::Zero();
  bool have_pose_ = false;
  Eigen::Isometry3d T_last_ = Eigen::Isometry3d::Identity();  // last good pose
  double t_last_s_ = 0;
  // Motion over the last good frame pair and its duration, for the constant-velocity prediction.
  bool have_velocity_ = false;
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();
  double last_motion_dt_s_ = 0;
  std::vector<long> matched_births_;
  int inserted_ = 0;  // by the last UpdateModel
  double now_s_ = 0;  // the frame being tracked
  cv::Mat grey_, mask_;  // reused buffers
  // Corner tracking: the corners of the last frame with features (and those still tracked into it),
  // their world points, that frame's image (or of the last frame they were tracked into since).
  struct Corner {
    cv::Point2f px;          // in the image it was last seen in
    Eigen::Vector3d world;   // its point
    Eigen::Matrix3d cov;     // that point's covariance
  };
  bool have_prev_ = false;
  cv::Mat prev_grey_;
  std::vector<Corner> kept_;
  // The last TrackedGuess's inliers, at where they are in this image.
  std::vector<Corner> tracked_;
  cv::Mat taken_;  // reused: pixels near this frame's features
};

}  // namespace navstack
