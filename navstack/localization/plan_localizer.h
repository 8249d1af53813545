// Localisation mode "vo+plan": visual odometry corrected by matching what the waist camera's depth
// sees against the parsed floor plan (issue #13, section 1).
//
// Method.
//  - The inner localizer (VoLocalizer, the waist camera's odometry) gives T_vo_camera per frame, in
//    its own frame (which starts at the start pose and drifts). This localizer keeps a plane
//    correction C (a 2-D rigid transform, world <- VO frame, identity at the start) and reports the
//    camera at C * T_vo_camera; MountedCameraLocalizer then turns it into the body's pose as for "vo".
//  - Scan: every keyframe_interval_s a frame's depth is subsampled (every pixel_stride-th pixel),
//    its points put in the VO frame at that frame's VO pose, and those whose height above the floor
//    is in [min_height_m, max_height_m] (the height is the point's z minus the camera's z plus the
//    mount's camera height, so the odometry's drift in z does not matter) and whose range is at most
//    max_range_m are kept, as 2-D points. The last history_frames keyframes are kept. At a match the
//    points are put in the body frame of the current VO pose (camera -> body by the mount) and
//    binned by LocalGridScan (one point per scan_cell_m cell).
//  - Map: a PlanMatcher over the wall mask of the parsed plan image (WallMaskFromPlan: dark ink, the
//    OCR'd text boxes erased) at the plan's scale, in plan metres. `T_world_plan_px` (plan pixels ->
//    world metres) places the plan in the world: interim, the scenario's registration (issue #13
//    section 0 wants the stack to work in plan metres without it).
//  - Tracking match, every match_interval_s while the odometry tracks: the window (window.linear_m,
//    window.angular_rad) about the corrected body pose, two modes. The match is accepted when the
//    best score is at least min_score and not ambiguous (runner-up score / best score at most
//    max_ambiguity: a corridor whose doors repeat within the window, a symmetric room). An accepted
//    match moves the pose toward the match by a Kalman gain P (P + R)^-1 (P: the pose's covariance
//    since the last fix, R: the match's spread plus a floor; the heading likewise), and C is set so
//    that the current VO pose maps to the new pose. A rejected match leaves the VO pose alone.
//    Ambiguous along one direction only (the runner-up is the best shifted, by at least
//    mode_separation_m, at nearly its heading: the walls of a corridor look the same a metre on),
//    the match is applied "partly": its covariance is made huge along the direction of the
//    ambiguity (the long axis of the match's spread when that is clearly elongated, else, while the
//    pose is known to a third of the window, the shift to the runner-up), so the heading and the
//    position across the corridor are corrected and the position along it stays the odometry's
//    (reported as partial, not accepted).
//    A match farther than gate_sd from the pose in position or heading (the pose's and the match's
//    covariance together) is not accepted ("disagrees") and doubles the pose's covariances; a
//    tracking match that finds nothing scoring min_score multiplies them by 1.5: a lasting
//    disagreement widens the window and the gate until a match is taken. An odometry step faster than max_speed_mps or
//    max_turn_rate_rad_s (a jump or restart) empties the history, since a scan would smear across it.
//  - Uncertainty: a position variance (m^2) and a heading variance (rad^2) that grow with the
//    distance and turn the odometry reports (odometry_drift_per_m, odometry_drift_rad_per_rad) and,
//    while the odometry is lost, with lost_growth_mps per second (held_lost_growth_mps while guidance
//    holds the walker; never past the plan's diagonal) and the heading with
//    lost_growth_rad_s plus the last turn rate the odometry saw (the pose is held then, the walker
//    is not); an accepted match sets them to the gain's posterior. confidence() =
//    exp(-position_sd / confidence_scale_m) in (0, 1].
//  - Start: the pose the odometry starts from, known to start_sd_m and start_sd_rad. A walker who
//    says where they stand ("at the EXIT") gives a position within metres and no heading.
//  - Global match: when the confidence is below global_below_confidence, at most every
//    global_interval_s, a match on the current frame's points alone (the VO poses of the history
//    are not trusted then; its pixels at a quarter of pixel_stride): every heading within 3 sd of
//    the pose while its position sd is at most global_window_below_sd_m (and then it must agree with
//    the pose, as a tracking match), else the whole plan (MatchGlobal). It is accepted with the
//    same score test and a stricter ambiguity test (global_max_ambiguity); an accepted global match
//    replaces the pose (gain 1).
//  - While the heading is unknown (sd above sign_max_heading_sd_rad), a tracking match searches
//    every heading within its window, is as strict about ambiguity (global_max_ambiguity), and an
//    ambiguous one keeps its modes as hypotheses, as a global match does.
//  - Door signs (mode "full", once SetSignLandmarks has given the schema's door signs): the caller
//    asks WantsHeadFrame each step; it says yes when a sign's place is within sign_ask_within_m
//    and sign_ask_bearing_rad of the head camera's view at the corrected pose, at most every
//    sign_min_interval_s and after sign_min_move_m or sign_min_turn_rad of motion since the last
//    frame, or every sign_lost_interval_s whatever the view while the confidence is below
//    global_below_confidence (a sign anywhere finds the walker again). The plates read in that frame
//    go to ObserveSigns, which updates the pose by each (FixFromSign, sign_landmarks.h: range and
//    bearing from the head camera, iterated EKF over position and heading) and sets C as a match
//    does; a sighting that disagrees with the pose widens its covariances by 1.5. One sign read
//    with the heading unknown places the walker anywhere on a circle about it, so no fix is made
//    from the pose alone while its heading sd exceeds sign_max_heading_sd_rad; instead:
//  - Hypotheses: a global match that is ambiguous (a corridor the same under a half turn, doors
//    that repeat) keeps its modes as hypotheses (each a correction C_i, moving with the odometry).
//    A sign read then is fitted from each hypothesis (its pose known to hypothesis_sd_m and
//    hypothesis_sd_rad); when exactly one agrees, it is taken (the fix's pose, gain 1); the
//    hypotheses are dropped at any accepted match or fix, and after hypothesis_max_m of odometry
//    (their poses are then no better known than the pose itself).
//  - A sign about which every heading is tried: the modes are a sample (along a corridor they lie
//    a metre or so apart, and the walker may stand between them or past the last), and with the
//    heading unknown one sign alone places the walker anywhere on a circle about its plate. So
//    while hypotheses are held, or the heading sd exceeds sign_max_heading_sd_rad, a sign read is
//    placed at sign_circle_headings headings about each candidate place of its plate (both sides
//    of its door), keeping the placements whose camera stands on the hall side of the door's wall
//    (a plate faces the hall: toward the door's entry node), within gate_chi2 of the pose's
//    position prior, and where the last scan the matcher ran on, matched within a small window
//    (the sighting's range sd plus the plate's spread; a half heading step), scores at least
//    global_max_ambiguity times the best that scan scored anywhere. Each placement is weighed by
//    its walls' score times the prior's exp(-chi2 / 2); the best place is taken (the heading the
//    walls give, the position the sign gives at it, then the sign's fix) unless another place is
//    within max_ambiguity of its weight: the other side of the same door leaves the side open (the
//    fix is made from the door's centre), anything else is ambiguous and nothing is taken. A
//    hypothesis that alone agrees with a sign is taken only when this place is the same.
//  - Kidnap: a sign that disagrees with the pose far beyond the gate (chi-square above
//    relocate_chi2: it names a room metres from where the pose is) while the heading is known is
//    fitted again from the pose with its position unknown (relocate_sd_m); two such sightings in
//    a row (within relocate_within_s, of two different signs, no sign fix between: a plan match
//    between does not count, since a window about a wrong pose in a corridor that repeats fits too)
//    whose placements agree (within the gate of both their covariances: a sign's side of its door
//    is often open) put the walker there (the second fitted from the first): one misread plate,
//    however often read, does not move the walker; a kidnap does.
// Every threshold is an option in units of the sensor or the plan, none fitted to one plan.
// Deterministic. Not thread-safe (one Update at a time, as every Localizer).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "navstack/localization.h"
#include "navstack/localization/plan_matcher.h"
#include "navstack/localization/sign_landmarks.h"

namespace navstack {

struct PlanLocalizerOptions {
  double keyframe_interval_s = 0.1;  // a frame's depth joins the history this often, (0, 10]
  int history_frames = 10;           // keyframes in a tracking scan, [1, 100]
  int pixel_stride = 4;              // depth subsampling, [1, 64]
  double min_height_m = 0.3;         // wall-height band above the floor, [0, max_height_m)
  double max_height_m = 1.8;
  double max_range_m = 5.0;     // depth readings farther than this are dropped, (0, 20]
  double scan_cell_m = 0.05;    // LocalGridScan's cell, (0, 1]
  int min_scan_points = 40;     // fewer scan cells: no match, >= 1
  double match_interval_s = 0.5;  // tracking matches this often, (0, 60]
  SearchWindow window{1.5, 0.35};  // about the corrected pose
  // A match scoring less is not accepted, [0, 1]: the score is the mean wall likelihood of the
  // scan's cells (exp(-d^2 / 2 sigma^2)), 0.75 is about a wall within sigma of most of them.
  double min_score = 0.75;
  double max_ambiguity = 0.9;      // runner-up / best above this: ambiguous, not accepted, [0, 1]
  // An ambiguous tracking match whose runner-up turns by at most this from the best is ambiguous
  // along one direction only, and corrects the heading and the position across it. [0, pi]
  double partial_max_turn_rad = 0.06;
  // A match whose position is farther than this many sd (of the pose's and the match's covariance
  // together) from the pose disagrees with the odometry: not accepted, and the pose's covariance
  // is doubled, so that a disagreement that lasts widens the window until it is accepted. > 0
  double gate_sd = 5.0;
  // An odometry step faster than this (a jump, a restart on a fresh model) empties the history:
  // the scan would smear across it. > 0
  double max_speed_mps = 3.0;
  double max_turn_rate_rad_s = 4.0;
  double match_floor_sd_m = 0.05;    // added to the match's spread (position sd), > 0
  double match_floor_sd_rad = 0.02;  // ... heading sd, > 0
  double odometry_drift_per_m = 0.03;       // position sd grows by this per metre walked, >= 0
  double odometry_drift_rad_per_rad = 0.1;   // heading sd per radian turned, >= 0
  double odometry_drift_rad_per_m = 0.01;    // heading sd per metre walked, >= 0
  double lost_growth_mps = 1.0;     // position sd per second while the odometry is lost, >= 0
  // ... instead, while guidance holds the walker (SetWalkerHeld): a person asked to wait, or to turn
  // on the spot, shuffles at most a little. [0, lost_growth_mps]
  double held_lost_growth_mps = 0.1;
  // Heading sd per second while the odometry is lost, on top of the turn rate it last reported (the
  // walker may go on turning, and the odometry sees none of it: a few frames lost while turning on
  // the spot leave the heading unsure), >= 0.
  double lost_growth_rad_s = 0.1;
  double confidence_scale_m = 1.0;  // confidence = exp(-position sd / this), > 0
  // The start's prior (the pose the odometry starts from): sd of the position and of the heading. A
  // start from a spoken label ("at the EXIT") is metres and no heading (pi); a known pose, centimetres.
  double start_sd_m = 0.05;    // > 0
  double start_sd_rad = 0.02;  // (0, pi]
  double global_below_confidence = 0.2;  // a global match is tried below this confidence, [0, 1]
  // A global match searches 3 sd about the pose, every heading, while the position sd is at most
  // this (a prior of metres: a label start, a short blackout), and the whole plan above it. > 0
  double global_window_below_sd_m = 6.0;
  double global_interval_s = 2.0;        // ... at most this often, > 0
  double global_max_ambiguity = 0.8;     // [0, 1]
  // Door signs (mode "full").
  double sign_ask_within_m = 5.0;       // (0, 50]
  double sign_ask_bearing_rad = 0.45;   // (0, pi]: the head camera's half view is 0.48 rad at 4:3
  double sign_min_interval_s = 0.5;     // > 0
  double sign_min_move_m = 0.5;         // >= 0
  double sign_min_turn_rad = 0.17;      // >= 0
  double sign_lost_interval_s = 1.0;    // > 0
  double sign_max_heading_sd_rad = 0.5;  // (0, pi]: above it a sign alone fixes nothing
  int sign_circle_headings = 72;         // [8, 360]: headings tried about a sign (see Hypotheses)
  int global_modes = 4;                  // [2, 16]: distinct poses a global match keeps (hypotheses)
  double relocate_chi2 = 50.0;           // > 0
  double relocate_sd_m = 20.0;           // > 0
  double relocate_within_s = 5.0;        // > 0
  double hypothesis_sd_m = 0.3;          // > 0: a global match's mode, as a prior for a sign
  double hypothesis_sd_rad = 0.1;        // > 0
  double hypothesis_max_m = 5.0;         // > 0: hypotheses are dropped after this much odometry
  PlanGridOptions grid;
  // The spread neighbourhood is widened (the matcher's default of 3 cells saturates at 0.1 m sd): a
  // view of one wall face is then weighted as the loose fix it is.
  PlanMatcherOptions matcher = WideSpread();
  static PlanMatcherOptions WideSpread() {
    PlanMatcherOptions o;
    o.spread_cells = 8;
    o.spread_steps = 5;
    return o;
  }
  // Throws wf::InputError naming the field, e.g. "plan_localizer.history_frames = 0: must be in [1, 100]".
  void Validate() const;
};

// What the last match did.
struct PlanLocalizerMatch {
  double time_s = 0;
  bool global = false;
  bool tried = false;     // enough scan points to match
  bool accepted = false;  // score and ambiguity tests passed
  bool partial = false;   // ambiguous along one direction: heading and cross position applied
  int scan_points = 0;
  double score = 0;
  double runner_up_score = 0;
  Pose2 pose_plan;              // the best pose, plan metres (the body)
  Eigen::Vector2d correction_m = Eigen::Vector2d::Zero();  // how far it moved the pose, world
  double correction_rad = 0;
  double ms = 0;  // wall time of the match (scan building and search)
  std::string reason;  // why not (fully) accepted: "few points", "low score", "ambiguous", "ambiguous along ..."
};

struct PlanLocalizerStats {
  long matches = 0, accepted = 0, partial = 0, global_matches = 0, global_accepted = 0;
  long head_frames = 0, sign_sightings = 0, sign_fixes = 0, sign_disagreements = 0;
  long hypotheses_resolved = 0;  // ambiguous global matches a sign settled
  long sign_circle_fixes = 0;    // signs placed with the heading unknown, checked by the walls
  long relocations = 0;          // poses moved by two signs that disagreed with them (a kidnap)
  double match_ms_total = 0, global_ms_total = 0;
};

class PlanLocalizer : public Localizer {
 public:
  // `vo`: the odometry's localizer (camera poses), not null. `T_body_camera`: the waist camera's
  // mount (as MountedCameraLocalizer). `wall_mask`, `m_per_px`: the plan's walls and scale (see
  // PlanGrid). `T_world_plan_px`: plan pixels -> world metres, a similarity whose scale is m_per_px
  // (possibly mirrored). `log`, when set, is told one line per match (time, what, text). Throws
  // wf::InputError for bad options, a bad mask or scale, or a registration that is not a rigid
  // motion of plan metres.
  PlanLocalizer(std::unique_ptr<Localizer> vo, const Eigen::Isometry3d& T_body_camera,
                const cv::Mat& wall_mask, double m_per_px, const Eigen::Affine2d& T_world_plan_px,
                const PlanLocalizerOptions& options = {},
                std::function<void(double, const std::string&, const std::string&)> log = {});
  PoseEstimate Update(const sensors::RgbdFrame& frame) override;
  std::string mode() const override { return landmarks_.empty() ? "vo+plan" : "full"; }
  void SetWalkerHeld(bool held) override { held_ = held; }

  // Door signs as landmarks (mode "full"): world places from the parsed schema
  // (SignLandmarksFromSchema). Throws wf::InputError for bad options.
  void SetSignLandmarks(std::vector<SignLandmark> landmarks, const SignLandmarkOptions& options = {});
  // Whether a head frame now could show a sign (see above); `t_s` the last Update's frame time.
  // Counts the frame as asked for when it says yes.
  bool WantsHeadFrame(double t_s);
  // The sightings of the head frame asked for, taken at the last Update's state: each updates the
  // pose (or not, the fix says why).
  std::vector<SignFix> ObserveSigns(const std::vector<SignSighting>& sightings, double t_s);
  const std::vector<SignLandmark>& sign_landmarks() const { return landmarks_; }
  // The poses of the hypotheses held (the modes of the last ambiguous global match), world plane.
  std::vector<Eigen::Isometry2d> hypotheses() const;
  const SignLandmarkOptions& sign_options() const { return sign_options_; }

  double confidence() const;
  // (x, y, theta) covariance of the corrected body pose, world axes (the model above).
  Eigen::Matrix3d covariance() const;
  const PlanLocalizerMatch& last_match() const { return last_match_; }
  const PlanLocalizerStats& stats() const { return stats_; }
  // The correction: world <- VO frame, on the plane.
  Eigen::Isometry2d correction() const { return C_; }
  const PlanMatcher& matcher() const { return matcher_; }

 private:
  struct Keyframe {
    std::vector<Eigen::Vector2d> points_vo;  // wall-height points on the plane, VO frame
  };
  std::vector<Eigen::Vector2d> WallPoints(const sensors::RgbdFrame& frame,
                                          const Eigen::Isometry3d& T_vo_camera, int stride) const;
  Eigen::Isometry2d BodyOnPlane(const Eigen::Isometry3d& T_vo_camera) const;
  void RunMatch(double t_s, const Eigen::Isometry2d& vo_body, const std::vector<Eigen::Vector2d>& points_vo,
                bool global);
  // Widens the pose's covariances by `factor` (a match or sign that disagrees, a window with no fit).
  void Widen(double factor);
  // The kidnap rule (see above) for a sighting `s` that disagrees far with the pose `x`: the fix that
  // relocates the walker when it is the second of two agreeing signs, else nullopt (the first is
  // kept pending). `how` says which, for the log.
  std::optional<SignFix> Relocate(const SignSighting& s, const Eigen::Vector3d& x, double t_s, std::string* how);
  // The fix at the one place about the sign `s` (heading unknown) that the last scan's walls and
  // the position prior of `x` agree with (see above), or why not; `how` gets counts, for the log.
  SignFix FixOnSignCircle(const SignSighting& s, const Eigen::Vector3d& x, std::string* how) const;
  // A hypothesis's pose as a sign fit's prior: hypothesis_sd_m, hypothesis_sd_rad.
  Eigen::Matrix3d HypothesisCovariance() const;
  // A hypothesis's fix and FixOnSignCircle's are one place (x, y, heading): headings a step or two
  // apart, positions within the two sides of a door and the tracking window.
  bool SamePlace(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  std::unique_ptr<Localizer> vo_;
  Eigen::Isometry3d T_body_camera_;
  Eigen::Isometry3d T_camera_body_;
  PlanLocalizerOptions options_;
  PlanMatcher matcher_;
  Eigen::Isometry2d T_world_planm_;  // plan metres -> world
  std::function<void(double, const std::string&, const std::string&)> log_;

  Eigen::Isometry2d C_ = Eigen::Isometry2d::Identity();
  bool started_ = false;
  Eigen::Isometry2d last_vo_body_ = Eigen::Isometry2d::Identity();
  double turn_rate_rad_s_ = 0;  // the odometry's last turn rate (while it tracked)
  bool held_ = false;  // guidance holds the walker
  double max_sd_m_;    // the plan's diagonal: the position sd never grows past it
  Eigen::Matrix2d P_;  // position covariance, world (the start's: options.start_sd_m)
  double var_rad_;     // heading variance
  double last_keyframe_s_ = -1e18, last_match_s_ = -1e18, last_global_s_ = -1e18, last_t_s_ = 0;
  std::vector<Keyframe> history_;
  // The last scan the matcher was run on (body frame, where the odometry then was) and the best
  // score it found; reset when the odometry is lost (its poses across a loss are not one frame).
  std::optional<PlanScan> last_scan_;
  Eigen::Isometry2d last_scan_vo_body_ = Eigen::Isometry2d::Identity();
  double last_scan_score_ = 0;
  PlanLocalizerMatch last_match_;
  PlanLocalizerStats stats_;
  std::vector<SignLandmark> landmarks_;
  SignLandmarkOptions sign_options_;
  std::vector<Eigen::Isometry2d> hypotheses_;  // corrections (world <- VO frame), best first
  double hypotheses_odometry_m_ = 0;            // odometry walked since they were made
  // The first of two strongly disagreeing sightings: the correction its placement gives, and when.
  std::optional<Eigen::Isometry2d> relocate_C_;
  Eigen::Matrix3d relocate_P_ = Eigen::Matrix3d::Identity();  // ... and its covariance
  int relocate_landmark_ = -1;  // ... and the sign it came from (the second must be another)
  double relocate_s_ = -1e18;
  double last_ask_s_ = -1e18;
  Eigen::Isometry2d last_ask_pose_ = Eigen::Isometry2d::Identity();
};

// The plan's wall mask as the matcher wants it: the dark ink of `plan_image` (CV_8UC1 or CV_8UC3 BGR;
// grey below `dark_below`) with each of `text_boxes` (polygons in plan pixels, e.g. the parser's
// TextRead::box_px) erased. Throws wf::InputError for an empty image or another type.
cv::Mat WallMaskFromPlan(const cv::Mat& plan_image, const std::vector<std::vector<cv::Point2d>>& text_boxes,
                         int dark_below = 128);

}  // namespace navstack
