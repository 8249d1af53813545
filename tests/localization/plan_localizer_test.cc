// PlanLocalizer (mode vo+plan): on a generated building, with depth cast from its true walls, an
// odometry that drifts to 0.5 m and 5 degrees is pulled back onto the plan; after the odometry is
// lost for 3 s (the pose held, the walker walking on) a wider match finds the walker again; in a
// corridor that is the same under a half turn a global match is ambiguous and not accepted (the
// held pose stays); bad options are named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/localization/plan_localizer.h"
#include "worlds/plan_generator.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kWallHeightM = 2.5;
constexpr double kCameraHeightM = 0.8;

double AngleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

Eigen::Isometry2d Iso(double x, double y, double theta) {
  Eigen::Isometry2d T = Eigen::Isometry2d::Identity();
  T.linear() = Eigen::Rotation2Dd(theta).toRotationMatrix();
  T.translation() << x, y;
  return T;
}
double AngleOf(const Eigen::Isometry2d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

// The waist camera: 0.1 m ahead of the body's centre, 0.8 m up, looking along the body's x.
Eigen::Isometry3d Mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera x = body -y, y = body -z, z = body x
  T.translation() << 0.1, 0, kCameraHeightM;
  return T;
}

Eigen::Isometry3d CameraOf(const Eigen::Isometry2d& body) {
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
  B.linear().topLeftCorner<2, 2>() = body.linear();
  B.translation().head<2>() = body.translation();
  return B * Mount();
}

// A plan in metres: mask pixel (u, v) is plan (u s, (rows - 1 - v) s); the world is plan metres.
struct Plan {
  cv::Mat walls;  // what the camera sees (true walls), nonzero = wall
  cv::Mat map;    // what the localizer matches against
  double s = 0.05;
  Eigen::Affine2d T_world_plan_px() const {
    Eigen::Affine2d A = Eigen::Affine2d::Identity();
    A.linear() << s, 0, 0, -s;
    A.translation() << 0, (walls.rows - 1) * s;
    return A;
  }
  bool WallAt(double x, double y) const {
    const int u = static_cast<int>(std::lround(x / s));
    const int v = walls.rows - 1 - static_cast<int>(std::lround(y / s));
    if (u < 0 || v < 0 || u >= walls.cols || v >= walls.rows) return false;  // nothing beyond the plan
    return walls.at<uint8_t>(v, u) != 0;
  }
};

// Depth of a pinhole camera with a level optical axis in a world of vertical walls kWallHeightM high
// on a floor: per column the horizontal ray is marched (quarter pixel) to the first wall; per row
// the reading is that wall, the floor or the ceiling, whichever the ray meets first.
sensors::RgbdFrame RenderDepth(const Plan& plan, const Eigen::Isometry2d& body, double t_s) {
  sensors::RgbdFrame f;
  f.intrinsics = sensors::CameraIntrinsics::FromVerticalFov(160, 120, 45 * kPi / 180);
  const sensors::CameraIntrinsics& K = f.intrinsics;
  f.timestamp = std::chrono::nanoseconds(static_cast<int64_t>(std::llround(t_s * 1e9)));
  f.depth_m = cv::Mat(K.height, K.width, CV_32FC1, cv::Scalar(0));
  const Eigen::Isometry3d T = CameraOf(body);
  const Eigen::Vector2d c = T.translation().head<2>();
  const Eigen::Vector2d fwd = T.linear().col(2).head<2>().normalized();
  const Eigen::Vector2d right = T.linear().col(0).head<2>().normalized();
  for (int u = 0; u < K.width; ++u) {
    const double a = (u - K.cx) / K.fx;
    const Eigen::Vector2d d = (fwd + a * right).normalized();
    double r = 0;
    const double step = plan.s / 4;
    while (r < 8.0 && !plan.WallAt(c.x() + r * d.x(), c.y() + r * d.y())) r += step;
    if (r >= 8.0) continue;
    const double z_wall = r / std::sqrt(1 + a * a);
    for (int v = 0; v < K.height; ++v) {
      const double b = (v - K.cy) / K.fy;  // down
      const double h = kCameraHeightM - z_wall * b;
      double z = z_wall;
      if (h < 0) z = kCameraHeightM / b;
      if (h > kWallHeightM) z = (kWallHeightM - kCameraHeightM) / -b;
      f.depth_m.at<float>(v, u) = static_cast<float>(z);
    }
  }
  return f;
}

// The odometry as a script: the camera pose per frame, or lost (the last good pose, valid = false).
class ScriptedVo : public Localizer {
 public:
  ScriptedVo() = default;
  explicit ScriptedVo(const Eigen::Isometry3d& held) : held_(held) {}
  void Next(const Eigen::Isometry3d& T, bool valid) { T_ = T; valid_ = valid; }
  PoseEstimate Update(const sensors::RgbdFrame& frame) override {
    if (valid_) held_ = T_;
    PoseEstimate e;
    e.time = frame.timestamp;
    e.T_world_camera = held_;
    e.position_m = held_.translation().head<2>();
    e.valid = valid_;
    return e;
  }
  std::string mode() const override { return "scripted"; }

 private:
  Eigen::Isometry3d T_ = Eigen::Isometry3d::Identity(), held_ = Eigen::Isometry3d::Identity();
  bool valid_ = true;
};

Eigen::Isometry2d BodyOf(const PoseEstimate& e) {
  const Eigen::Isometry3d B = e.T_world_camera * Mount().inverse();
  const Eigen::Vector3d x = B.linear().col(0);
  return Iso(B.translation().x(), B.translation().y(), std::atan2(x.y(), x.x()));
}

void FillQuad(cv::Mat* m, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double thickness) {
  const Eigen::Vector2d d = (p1 - p0).normalized();
  const Eigen::Vector2d h = Eigen::Vector2d(-d.y(), d.x()) * (0.5 * thickness);
  std::vector<cv::Point> quad;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(p0 + h), Eigen::Vector2d(p1 + h), Eigen::Vector2d(p1 - h),
                                   Eigen::Vector2d(p0 - h)}) {
    quad.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  }
  cv::fillConvexPoly(*m, quad, cv::Scalar(255));
}

// A generated L-shaped building: the camera sees its true walls, the localizer matches against its
// drawn image's dark ink (walls, door leaves and arcs, room numbers: no parser here).
struct Building {
  Plan plan;
  std::vector<Eigen::Vector2d> route_m;  // corridor centre line, plan metres
};

Building MakeBuilding() {
  worlds::PlanGeneratorOptions go;
  go.seed = 3;
  go.layout = "L";
  go.rooms = 10;
  const worlds::GeneratedPlan g = worlds::GeneratePlan(go);
  Building b;
  b.plan.s = g.truth.scale_m_per_px;
  b.plan.walls = cv::Mat(g.clean.size(), CV_8UC1, cv::Scalar(0));
  for (const worlds::WallSegment& w : g.truth.walls) FillQuad(&b.plan.walls, w.p0_px, w.p1_px, w.thickness_px);
  b.plan.map = WallMaskFromPlan(g.clean, {});
  // The route: the graph path from node 0 to the node farthest from it (hops along the edges).
  const auto& nodes = g.truth.graph_nodes;
  std::vector<double> dist(nodes.size(), 1e18);
  std::vector<int> prev(nodes.size(), -1);
  dist[0] = 0;
  for (size_t it = 0; it < nodes.size(); ++it) {
    for (const worlds::GraphEdge& e : g.truth.graph_edges) {
      for (auto [a, c] : {std::pair{e.a, e.b}, std::pair{e.b, e.a}}) {
        if (dist[a] + e.length_px < dist[c]) { dist[c] = dist[a] + e.length_px; prev[c] = a; }
      }
    }
  }
  int far = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (dist[i] < 1e17 && dist[i] > dist[far]) far = static_cast<int>(i);
  }
  for (int n = far; n >= 0; n = prev[n]) b.route_m.insert(b.route_m.begin(), g.truth.PixelToWorld(nodes[n].px));
  return b;
}

// Body poses every `step_m` along a polyline, heading along each segment, stopping 2 m short of
// its end (the route ends at a dead end: a walker does not walk into the end wall, where the view
// is one wall face a few cells wide).
std::vector<Eigen::Isometry2d> Walk(const std::vector<Eigen::Vector2d>& line, double step_m) {
  std::vector<Eigen::Isometry2d> out;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double len = d.norm();
    if (len < 1e-6) continue;
    const double th = std::atan2(d.y(), d.x());
    for (double s = 0; s < len; s += step_m) {
      const Eigen::Vector2d p = line[i] + d * (s / len);
      out.push_back(Iso(p.x(), p.y(), th));
    }
  }
  out.resize(out.size() - std::min(out.size(), static_cast<size_t>(std::lround(2.0 / step_m))));
  return out;
}

struct RunResult {
  double mean_err_m = 0, final_err_m = 0, final_err_rad = 0, max_err_after_m = 0;
  double vo_final_err_m = 0, vo_final_err_rad = 0;
  long matches = 0, accepted = 0;
  double final_confidence = 0;
};

TEST(PlanLocalizer, PullsADriftingOdometryBackOntoTheGeneratedPlan) {
  const Building b = MakeBuilding();
  const std::vector<Eigen::Isometry2d> walk = Walk(b.route_m, 0.05);  // 0.5 m/s at 10 Hz
  ASSERT_GT(walk.size(), 200u) << "route of " << walk.size() * 0.05 << " m";
  auto vo = std::make_unique<ScriptedVo>();
  ScriptedVo* script = vo.get();
  PlanLocalizer loc(std::move(vo), Mount(), b.plan.map, b.plan.s, b.plan.T_world_plan_px());
  // The odometry's error grows linearly with the frame to 0.5 m (diagonally, on world axes, so that
  // it does not jump at the corners) and 5 degrees.
  RunResult r;
  for (size_t k = 0; k < walk.size(); ++k) {
    const double f = static_cast<double>(k) / (walk.size() - 1);
    const Eigen::Isometry2d vo_body =
        Iso(0.5 * f * std::sqrt(0.5), 0.5 * f * std::sqrt(0.5), 0) * walk[k] * Iso(0, 0, 5 * kPi / 180 * f);
    script->Next(CameraOf(vo_body), true);
    const Eigen::Isometry2d est = BodyOf(loc.Update(RenderDepth(b.plan, walk[k], 0.1 * k)));
    const double err = (est.translation() - walk[k].translation()).norm();
    r.mean_err_m += err / walk.size();
    r.final_err_m = err;
    r.final_err_rad = AngleDiff(AngleOf(est), AngleOf(walk[k]));
    r.vo_final_err_m = (vo_body.translation() - walk[k].translation()).norm();
    r.vo_final_err_rad = AngleDiff(AngleOf(vo_body), AngleOf(walk[k]));
    if (k > walk.size() / 4) r.max_err_after_m = std::max(r.max_err_after_m, err);
  }
  r.matches = loc.stats().matches;
  r.accepted = loc.stats().accepted;
  r.final_confidence = loc.confidence();
  std::printf(
      "%.1f m walked: error mean %.3f m, max after the first quarter %.3f m, final %.3f m %.2f deg (odometry "
      "%.3f m %.2f deg); %ld of %ld matches accepted, %ld partly; confidence %.2f\n",
      walk.size() * 0.05, r.mean_err_m, r.max_err_after_m, r.final_err_m, r.final_err_rad * 180 / kPi,
      r.vo_final_err_m, r.vo_final_err_rad * 180 / kPi, r.accepted, r.matches, loc.stats().partial,
      r.final_confidence);
  EXPECT_NEAR(r.vo_final_err_m, 0.5, 1e-6);
  // The bound: the drawn ink lies up to about a pixel and a half (the wall's drawn thickness) off the
  // true wall faces the depth sees, the matcher's cells are 5 cm, and between two matches (0.25 m
  // walked) the odometry adds under 1 cm: three cells of position and 2 degrees (the scan's
  // angular step at 5 m is 0.6 degrees; along a corridor only partial fixes come), under a third
  // of what the odometry alone is off.
  EXPECT_LT(r.final_err_m, 0.15);
  EXPECT_LT(r.final_err_rad, 2 * kPi / 180);
  EXPECT_LT(r.max_err_after_m, 0.2);
  EXPECT_GT(r.accepted + loc.stats().partial, r.matches / 2);
  EXPECT_GT(r.final_confidence, 0.8);
}

TEST(PlanLocalizer, AfterThreeSecondsLostItFindsTheWalkerAgain) {
  const Building b = MakeBuilding();
  const std::vector<Eigen::Isometry2d> walk = Walk(b.route_m, 0.05);
  ASSERT_GT(walk.size(), 200u);
  auto vo = std::make_unique<ScriptedVo>();
  ScriptedVo* script = vo.get();
  PlanLocalizer loc(std::move(vo), Mount(), b.plan.map, b.plan.s, b.plan.T_world_plan_px());
  // Lost for frames [60, 90): the pose is held; the odometry then restarts from the held pose, so
  // from there on it is off by the 1.5 m walked blind.
  const size_t lost0 = 60, lost1 = 90;
  Eigen::Isometry2d offset = Eigen::Isometry2d::Identity();
  double min_conf = 1, err_lost_end = 0;
  for (size_t k = 0; k < walk.size(); ++k) {
    const bool lost = k >= lost0 && k < lost1;
    if (k == lost1) offset = walk[lost0 - 1] * walk[lost1].inverse();
    script->Next(CameraOf(offset * walk[k]), !lost);
    const Eigen::Isometry2d est = BodyOf(loc.Update(RenderDepth(b.plan, walk[k], 0.1 * k)));
    min_conf = std::min(min_conf, loc.confidence());
    if (k == lost1) err_lost_end = (est.translation() - walk[k].translation()).norm();
    if (k + 1 == walk.size()) {
      const double err = (est.translation() - walk[k].translation()).norm();
      std::printf("held %.2f m off when the odometry came back; final error %.3f m %.2f deg; confidence min %.2f "
                  "final %.2f; global matches %ld (%ld accepted)\n",
                  err_lost_end, err, AngleDiff(AngleOf(est), AngleOf(walk[k])) * 180 / kPi, min_conf,
                  loc.confidence(), loc.stats().global_matches, loc.stats().global_accepted);
      EXPECT_LT(err, 0.15);
      EXPECT_LT(AngleDiff(AngleOf(est), AngleOf(walk[k])), 2 * kPi / 180);
    }
  }
  EXPECT_GT(err_lost_end, 1.0);  // the held pose was really off
  EXPECT_LT(min_conf, 0.2);      // the loss showed in the confidence ...
  EXPECT_GT(loc.confidence(), 0.8);  // ... and it came back
}

// While the odometry is lost the position sd grows with time: at lost_growth_mps while the walker
// may be walking, at held_lost_growth_mps while guidance holds them (SetWalkerHeld), and never past
// the plan's diagonal (a walker is somewhere on the plan).
TEST(PlanLocalizer, LostThePositionDoubtGrowsSlowlyWhileTheWalkerIsHeldAndStopsAtThePlansSize) {
  const Building b = MakeBuilding();
  const PlanLocalizerOptions o;
  const double diagonal_m = std::hypot(b.plan.map.cols, b.plan.map.rows) * b.plan.s;
  auto sd_after = [&](double lost_s, bool held) {
    auto vo = std::make_unique<ScriptedVo>(CameraOf(Iso(5, 5, 0)));
    ScriptedVo* script = vo.get();
    PlanLocalizer loc(std::move(vo), Mount(), b.plan.map, b.plan.s, b.plan.T_world_plan_px());
    loc.SetWalkerHeld(held);
    sensors::RgbdFrame blank = RenderDepth(b.plan, Iso(5, 5, 0), 0);
    blank.depth_m.setTo(0);  // nothing to match: only the growth acts
    script->Next(CameraOf(Iso(5, 5, 0)), true);
    loc.Update(blank);
    script->Next(CameraOf(Iso(5, 5, 0)), false);
    for (double t = 0.1; t <= lost_s + 1e-9; t += 0.1) {
      blank.timestamp = std::chrono::nanoseconds(static_cast<int64_t>(std::llround(t * 1e9)));
      loc.Update(blank);
    }
    const Eigen::Matrix2d P = loc.covariance().topLeftCorner<2, 2>();
    return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P).eigenvalues().maxCoeff());
  };
  EXPECT_NEAR(sd_after(10, true), o.start_sd_m + 10 * o.held_lost_growth_mps, 0.02);
  EXPECT_NEAR(sd_after(10, false), o.start_sd_m + 10 * o.lost_growth_mps, 0.05);
  ASSERT_LT(diagonal_m, 300 * o.lost_growth_mps);
  EXPECT_NEAR(sd_after(300, false), diagonal_m, 1e-6);
}

// A start from a spoken label: the odometry starts 2.2 m from the walker, facing the wrong way
// (the label gives metres and no heading). Standing, then walking, the matches find the walker in
// the plan's own frame, and until they do the confidence says the pose is not known.
TEST(PlanLocalizer, AStartFromALabelWithNoHeadingFindsTheWalker) {
  const Building b = MakeBuilding();
  std::vector<Eigen::Isometry2d> walk = Walk(b.route_m, 0.05);
  ASSERT_GT(walk.size(), 200u);
  walk.insert(walk.begin(), 20, walk.front());  // 2 s standing at the start
  auto vo = std::make_unique<ScriptedVo>();
  ScriptedVo* script = vo.get();
  PlanLocalizerOptions o;
  o.start_sd_m = 3.0;
  o.start_sd_rad = kPi;
  PlanLocalizer loc(std::move(vo), Mount(), b.plan.map, b.plan.s, b.plan.T_world_plan_px(), o);
  const Eigen::Isometry2d guess = Iso(walk[0].translation().x() + 2.0, walk[0].translation().y() - 1.0, 0.0);
  const double true_heading = AngleOf(walk[0]);
  ASSERT_GT(AngleDiff(true_heading, 0.0), 30 * kPi / 180) << "the guess must face the wrong way";
  const Eigen::Isometry2d offset = guess * walk[0].inverse();
  double first_conf = -1, err = 1e9, head = 1e9;
  for (size_t k = 0; k < walk.size(); ++k) {
    script->Next(CameraOf(offset * walk[k]), true);
    const Eigen::Isometry2d est = BodyOf(loc.Update(RenderDepth(b.plan, walk[k], 0.1 * k)));
    if (k == 0) first_conf = loc.confidence();
    err = (est.translation() - walk[k].translation()).norm();
    head = AngleDiff(AngleOf(est), AngleOf(walk[k]));
  }
  std::printf("first confidence %.2f; final error %.3f m %.2f deg, confidence %.2f; %ld of %ld matches accepted\n",
              first_conf, err, head * 180 / kPi, loc.confidence(), loc.stats().accepted, loc.stats().matches);
  EXPECT_LT(first_conf, 0.2);
  EXPECT_LT(err, 0.2);
  EXPECT_LT(head, 2 * kPi / 180);
  EXPECT_GT(loc.confidence(), 0.8);
}

// 20 m x 2 m, closed at both ends, doors at x 4.5-5.5 and 15.45-16.45 on both sides: the same
// under a half turn about its centre (the matcher test's corridor).
Plan Corridor() {
  Plan p;
  p.walls = cv::Mat(60, 420, CV_8UC1, cv::Scalar(0));
  auto wall = [&](double x0, double y0, double x1, double y1) {
    const int H = p.walls.rows;
    cv::rectangle(p.walls, cv::Point(static_cast<int>(std::lround(x0 / p.s)), H - 1 - static_cast<int>(std::lround(y0 / p.s))),
                  cv::Point(static_cast<int>(std::lround(x1 / p.s)), H - 1 - static_cast<int>(std::lround(y1 / p.s))),
                  cv::Scalar(255), cv::FILLED);
  };
  const double t = 0.1, y0 = 0.5, y1 = 2.45;
  for (double y : {y0, y1 - t}) {
    wall(0.5, y, 4.5, y + t);
    wall(5.5, y, 15.45, y + t);
    wall(16.45, y, 20.45, y + t);
  }
  wall(0.5, y0, 0.5 + t, y1);
  wall(20.45 - t, y0, 20.45, y1);
  p.map = p.walls.clone();
  return p;
}

// Standing at x = 3 facing the near doors while the odometry is lost: the confidence falls and the
// global match runs on the current frame.
PlanLocalizerMatch LostInCorridor(const Plan& plan, Eigen::Isometry2d* held, Eigen::Isometry2d* est,
                                  double* confidence) {
  const Eigen::Isometry2d truth = Iso(3.0, 1.475, 0.0);
  *held = Iso(2.6, 1.3, 0.1);  // where the odometry was when it lost its track
  auto vo = std::make_unique<ScriptedVo>(CameraOf(*held));
  ScriptedVo* script = vo.get();
  PlanLocalizer loc(std::move(vo), Mount(), plan.map, plan.s, plan.T_world_plan_px());
  PlanLocalizerMatch global;
  for (int k = 0; k < 60; ++k) {
    script->Next(CameraOf(*held), false);
    *est = BodyOf(loc.Update(RenderDepth(plan, truth, 0.1 * k)));
    if (loc.last_match().global) global = loc.last_match();
  }
  *confidence = loc.confidence();
  EXPECT_GE(loc.stats().global_matches, 1);
  return global;
}

TEST(PlanLocalizer, AnAmbiguousGlobalMatchInASymmetricCorridorIsNotAccepted) {
  Eigen::Isometry2d held, est;
  double confidence = 0;
  const PlanLocalizerMatch m = LostInCorridor(Corridor(), &held, &est, &confidence);
  std::printf("symmetric: best (%.2f, %.2f) %.1f deg, score %.3f runner-up %.3f, %s %s\n", m.pose_plan.x_m,
              m.pose_plan.y_m, m.pose_plan.theta_rad * 180 / kPi, m.score, m.runner_up_score,
              m.accepted ? "accepted" : "rejected:", m.reason.c_str());
  ASSERT_TRUE(m.tried);
  EXPECT_FALSE(m.accepted);
  EXPECT_EQ(m.reason, "ambiguous");
  EXPECT_GT(m.runner_up_score, 0.8 * m.score);
  // The pose is held, the confidence stays low.
  EXPECT_LT((est.translation() - held.translation()).norm(), 1e-6);
  EXPECT_LT(confidence, 0.2);

}

// Lost in the symmetric corridor with the held pose at the mirror image of the truth: the global
// match cannot tell the two apart and keeps both as hypotheses; a door sign read from the true pose
// names a room that only the true one can see, and the walker is put there. (Looking down the
// corridor's middle instead, the view is two parallel walls with gaps, which fit anywhere along it:
// the matcher scores wall likelihood only, and no hypothesis need be the true one.)
TEST(PlanLocalizer, ASignChoosesBetweenTheHypothesesOfASymmetricCorridor) {
  const Plan plan = Corridor();
  // Facing the west end wall from 2.4 m: its half turn (18.05, 1.6, 0) sees the same.
  const Eigen::Isometry2d truth = Iso(3.0, 1.35, kPi);
  const Eigen::Isometry2d mirrored = Iso(17.8, 1.65, 0.05);
  auto vo = std::make_unique<ScriptedVo>(CameraOf(mirrored));
  ScriptedVo* script = vo.get();
  PlanLocalizer loc(std::move(vo), Mount(), plan.map, plan.s, plan.T_world_plan_px());
  // Rooms off the corridor's doorways (x 4.5-5.5 and 15.45-16.45, both walls): 101 and 102 below
  // and above at the west end, 103 and 104 at the east end; and 100 and 105 through the end walls
  // (their doors not drawn: the landmarks need only the doors' places).
  std::vector<SignLandmark> signs;
  for (auto [text, x, y] : {std::tuple{"100", 0.6, 1.475}, std::tuple{"101", 5.0, 0.55}, std::tuple{"102", 5.0, 2.4},
                            std::tuple{"103", 15.95, 0.55}, std::tuple{"104", 15.95, 2.4},
                            std::tuple{"105", 20.35, 1.475}}) {
    signs.push_back({text, {x, y}, x < 1 || x > 20 ? Eigen::Vector2d(0.0, 1.0) : Eigen::Vector2d(1.0, 0.0)});
  }
  loc.SetSignLandmarks(signs);
  for (int k = 0; k < 60; ++k) {
    script->Next(CameraOf(mirrored), false);
    loc.Update(RenderDepth(plan, truth, 0.1 * k));
  }
  ASSERT_GE(loc.stats().global_matches, 1);
  const std::vector<Eigen::Isometry2d> h = loc.hypotheses();
  ASSERT_GE(h.size(), 2u) << "the ambiguous global match keeps its modes";
  double nearest = 1e9;
  for (const Eigen::Isometry2d& p : h) {
    std::printf("hypothesis (%.2f, %.2f) %.1f deg\n", p.translation().x(), p.translation().y(), AngleOf(p) * 180 / kPi);
    nearest = std::min(nearest, (p.translation() - truth.translation()).norm());
  }
  EXPECT_LT(nearest, 0.3) << "the true pose is among the hypotheses";
  // The sign of 100 on the end wall (beside its door, on the +y side), 2.5 m ahead.
  const SignLandmarkOptions so = loc.sign_options();
  const Eigen::Vector2d place = signs[0].door_m + so.side_offset_m * signs[0].along;
  const Eigen::Vector3d x(truth.translation().x(), truth.translation().y(), AngleOf(truth));
  const Eigen::Vector2d rb = SignMeasurement(x, place, so.head_offset_m);
  SignSighting s;
  s.text = "100";
  s.range_m = rb(0);
  s.bearing_rad = rb(1);
  s.height_m = so.sign_height_m;
  s.range_sd_m = 0.1 * rb(0);
  s.bearing_sd_rad = 0.01;
  const std::vector<SignFix> fixes = loc.ObserveSigns({s}, 6.0);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_TRUE(fixes[0].accepted) << fixes[0].reason;
  EXPECT_EQ(loc.stats().hypotheses_resolved, 1);
  EXPECT_TRUE(loc.hypotheses().empty());
  // The next update reports the walker where they are.
  script->Next(CameraOf(mirrored), true);
  const Eigen::Isometry2d est = BodyOf(loc.Update(RenderDepth(plan, truth, 6.1)));
  EXPECT_LT((est.translation() - truth.translation()).norm(), 0.3) << est.translation().transpose();
  EXPECT_LT(AngleDiff(AngleOf(est), kPi), 0.1);
}

// The corridor's four side doors as sign landmarks. Doors on the lower wall (y 0.55) open to the
// hall above them, those on the upper wall below: `along` as SignLandmarksFromSchema makes it, square
// to the door's way to the hall.
std::vector<SignLandmark> CorridorSigns() {
  std::vector<SignLandmark> signs;
  for (auto [text, x, y] : {std::tuple{"101", 5.0, 0.55}, std::tuple{"102", 5.0, 2.4}, std::tuple{"103", 15.95, 0.55},
                            std::tuple{"104", 15.95, 2.4}}) {
    signs.push_back({text, {x, y}, y < 1 ? Eigen::Vector2d(-1.0, 0.0) : Eigen::Vector2d(1.0, 0.0)});
  }
  return signs;
}

// Started with the heading unknown in the middle of the corridor, looking along it: the view (two
// parallel walls with doorways) fits a band of poses, and no mode of the match need be the true
// pose. A door sign read then is placed at every heading about its plate, each placement checked
// against the walls the last scan saw and against the start's position prior: one place fits, the
// true one, up to the side of its door the plate hangs on (the half turn about the sign would stand
// at the far end, facing the other way, where the end wall the scan saw is not).
TEST(PlanLocalizer, ASignReadWithTheHeadingUnknownIsPlacedWhereTheWallsAgree) {
  const Plan plan = Corridor();
  const Eigen::Isometry2d truth = Iso(11.0, 1.475, 0.0);
  const Eigen::Isometry2d guess = Iso(12.5, 1.2, kPi / 2);  // where the start label puts the walker
  auto vo = std::make_unique<ScriptedVo>();
  ScriptedVo* script = vo.get();
  PlanLocalizerOptions o;
  o.start_sd_m = 3.0;
  o.start_sd_rad = kPi;
  PlanLocalizer loc(std::move(vo), Mount(), plan.map, plan.s, plan.T_world_plan_px(), o);
  const std::vector<SignLandmark> signs = CorridorSigns();
  loc.SetSignLandmarks(signs);
  for (int k = 0; k <= 10; ++k) {
    script->Next(CameraOf(guess), true);
    loc.Update(RenderDepth(plan, truth, 0.1 * k));
  }
  ASSERT_LT(loc.confidence(), 0.2) << "the walls alone do not find the walker";
  const SignLandmarkOptions so = loc.sign_options();
  const Eigen::Vector2d place = signs[2].door_m + so.side_offset_m * signs[2].along;  // 103's, at x 15.2
  const Eigen::Vector2d rb =
      SignMeasurement({truth.translation().x(), truth.translation().y(), AngleOf(truth)}, place, so.head_offset_m);
  // A plate whose name is not on the plan fixes nothing.
  const SignSighting unknown{"199", rb(0), rb(1), so.sign_height_m, 0.08 * rb(0), 0.01};
  const SignFix none = loc.ObserveSigns({unknown}, 1.0).at(0);
  EXPECT_FALSE(none.accepted);
  EXPECT_NE(none.reason.find("no such room on the plan"), std::string::npos) << none.reason;
  const SignSighting s{"103", rb(0), rb(1), so.sign_height_m, 0.08 * rb(0), 0.01};
  const std::vector<SignFix> fixes = loc.ObserveSigns({s}, 1.0);
  ASSERT_EQ(fixes.size(), 1u);
  std::printf("fix: %s %s (%.2f, %.2f) %.1f deg; %ld placed about the sign, %ld hypotheses resolved\n",
              fixes[0].accepted ? "accepted" : "refused", fixes[0].reason.c_str(), fixes[0].pose(0), fixes[0].pose(1),
              fixes[0].pose(2) * 180 / kPi, loc.stats().sign_circle_fixes, loc.stats().hypotheses_resolved);
  ASSERT_TRUE(fixes[0].accepted) << fixes[0].reason;
  // Across the corridor and in heading the fix is sharp; along it, which side of its door the
  // plate hangs on is open (both fit the walls), and the doubt along says so.
  EXPECT_EQ(fixes[0].side, 0);
  EXPECT_NEAR(fixes[0].pose(1), truth.translation().y(), 0.1);
  EXPECT_LT(std::abs(fixes[0].pose(0) - truth.translation().x()), so.side_offset_m + 0.1);
  EXPECT_GT(std::sqrt(fixes[0].covariance(0, 0)), 0.5 * so.side_offset_m);
  EXPECT_LT(AngleDiff(fixes[0].pose(2), 0.0), 0.1);
  EXPECT_GT(loc.confidence(), 0.3);
}

// Kidnapped 11 m along the corridor without the stack being told: the pose is sure and wrong. A
// sign read where the walker is names a room metres from the believed pose: nothing moves yet (one
// misread plate must not move the walker). Plan matches about the wrong pose go on fitting the
// corridor's walls, and do not cancel it; a second, different sign that agrees with the first puts
// the walker where they are.
TEST(PlanLocalizer, TwoSignsThatAgreeMoveAKidnappedWalkerThoughTheWallsFitTheWrongPose) {
  const Plan plan = Corridor();
  // 10.95 m apart, facing the upper wall's doorway 1.5 m on from both: within the matcher's 5 m
  // range the walls look the same from either.
  const Eigen::Isometry2d believed = Iso(3.0, 1.475, 0.7), truth = Iso(13.95, 1.475, 0.7);
  auto vo = std::make_unique<ScriptedVo>();
  ScriptedVo* script = vo.get();
  PlanLocalizerOptions o;
  o.pixel_stride = 1;  // the test camera is 160 pixels wide: enough scan points to track
  PlanLocalizer loc(std::move(vo), Mount(), plan.map, plan.s, plan.T_world_plan_px(), o);
  const std::vector<SignLandmark> signs = CorridorSigns();
  loc.SetSignLandmarks(signs);
  const SignLandmarkOptions so = loc.sign_options();
  auto sighting = [&](int i) {
    const Eigen::Vector2d place = signs[i].door_m + so.side_offset_m * signs[i].along;
    const Eigen::Vector2d rb = SignMeasurement({truth.translation().x(), truth.translation().y(), AngleOf(truth)}, place,
                                               so.head_offset_m);
    return SignSighting{signs[i].text, rb(0), rb(1), so.sign_height_m, 0.08 * rb(0), 0.01};
  };
  // The odometry stands at the believed pose; the cameras see the true one.
  double t = 0;
  auto update = [&]() {
    script->Next(CameraOf(believed), true);
    const PoseEstimate e = loc.Update(RenderDepth(plan, truth, t));
    t += 0.1;
    return BodyOf(e);
  };
  update();
  const SignFix first = loc.ObserveSigns({sighting(2)}, t).at(0);  // 103
  EXPECT_FALSE(first.accepted) << first.reason;
  EXPECT_LT((update().translation() - believed.translation()).norm(), 0.5) << "one sign moves nothing";
  const long accepted_before = loc.stats().accepted;
  for (int k = 0; k < 10; ++k) update();
  ASSERT_GT(loc.stats().accepted, accepted_before) << "the walls fit the wrong pose";
  const SignFix second = loc.ObserveSigns({sighting(3)}, t).at(0);  // 104, within relocate_within_s
  EXPECT_TRUE(second.accepted) << second.reason;
  EXPECT_EQ(loc.stats().relocations, 1);
  const Eigen::Isometry2d est = update();
  EXPECT_LT((est.translation() - truth.translation()).norm(), 1.0) << est.translation().transpose();
  // Read alone, the same plate twice moves nothing.
  PlanLocalizer once(std::make_unique<ScriptedVo>(CameraOf(believed)), Mount(), plan.map, plan.s,
                     plan.T_world_plan_px(), o);
  once.SetSignLandmarks(signs);
  once.Update(RenderDepth(plan, truth, 0));
  EXPECT_FALSE(once.ObserveSigns({sighting(2)}, 0.1).at(0).accepted);
  EXPECT_FALSE(once.ObserveSigns({sighting(2)}, 0.2).at(0).accepted);
  EXPECT_EQ(once.stats().relocations, 0);
}

// A sign read while the heading is less certain than sign_max_heading_sd_rad, with no match
// offering hypotheses, fixes nothing (it would place the walker anywhere on a circle about the sign).
TEST(PlanLocalizer, NoSignFixWhileTheHeadingIsUncertain) {
  const Plan plan = Corridor();
  const Eigen::Isometry2d truth = Iso(3.0, 1.475, 0.0);
  PlanLocalizerOptions o;
  o.sign_max_heading_sd_rad = 0.01;  // the start's heading is known to 0.02 rad
  auto at_truth = [&]() {
    auto vo = std::make_unique<ScriptedVo>();
    vo->Next(CameraOf(truth), true);
    return vo;
  };
  PlanLocalizer loc(at_truth(), Mount(), plan.map, plan.s, plan.T_world_plan_px(), o);
  loc.SetSignLandmarks({{"101", {5.0, 0.55}, {1.0, 0.0}}});
  sensors::RgbdFrame blank;  // no depth: no match
  blank.intrinsics = sensors::CameraIntrinsics::FromVerticalFov(160, 120, 45 * kPi / 180);
  blank.depth_m = cv::Mat(120, 160, CV_32FC1, cv::Scalar(0));
  loc.Update(blank);
  const Eigen::Vector2d rb = SignMeasurement({3.0, 1.475, 0.0}, {4.25, 0.55}, loc.sign_options().head_offset_m);
  const SignSighting s{"101", rb(0), rb(1), 1.5, 0.1 * rb(0), 0.01};
  std::vector<SignFix> fixes = loc.ObserveSigns({s}, 0.0);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_FALSE(fixes[0].accepted);
  EXPECT_EQ(fixes[0].reason, "heading too uncertain");
  // With the default bound the same sighting fixes the pose.
  PlanLocalizer sure(at_truth(), Mount(), plan.map, plan.s, plan.T_world_plan_px());
  sure.SetSignLandmarks({{"101", {5.0, 0.55}, {1.0, 0.0}}});
  sure.Update(blank);
  fixes = sure.ObserveSigns({s}, 0.0);
  EXPECT_TRUE(fixes[0].accepted) << fixes[0].reason;
}

TEST(PlanLocalizer, BadOptionsAndRegistrationAreNamed) {
  const Plan p = Corridor();
  PlanLocalizerOptions o;
  o.history_frames = 0;
  try {
    PlanLocalizer(std::make_unique<ScriptedVo>(), Mount(), p.map, p.s, p.T_world_plan_px(), o);
    ADD_FAILURE() << "no throw";
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "plan_localizer.history_frames = 0: must be in [1, 100]");
  }
  Eigen::Affine2d scaled = p.T_world_plan_px();
  scaled.linear() *= 2;  // not the plan's scale
  EXPECT_THROW(PlanLocalizer(std::make_unique<ScriptedVo>(), Mount(), p.map, p.s, scaled), wf::InputError);
  EXPECT_THROW(WallMaskFromPlan(cv::Mat(), {}), wf::InputError);
}

}  // namespace
}  // namespace navstack
