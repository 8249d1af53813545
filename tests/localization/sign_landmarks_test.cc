// Door signs as landmarks (navstack/localization/sign_landmarks.h): the measurement's Jacobians, a
// plate ranged from its height in pixels, and the fix a sighting makes of a pose that is off: the
// right side of the door chosen when the pose can tell, the door's centre when it cannot, and no fix
// for a sighting that disagrees, sits at the wrong height, names no room, or fits two doors.
#include <gtest/gtest.h>

#include <cmath>

#include "navstack/localization/sign_landmarks.h"

namespace {

constexpr double kDeg = M_PI / 180.0;

// A corridor along +x with its wall at y = 2 (rooms above): door of 605 at x = 5, entry below it.
std::vector<navstack::SignLandmark> Corridor() {
  navstack::SignLandmark a;
  a.text = "605";
  a.door_m = {5.0, 2.0};
  a.along = {1.0, 0.0};
  navstack::SignLandmark b;
  b.text = "607";
  b.door_m = {9.0, 2.0};
  b.along = {1.0, 0.0};
  return {a, b};
}

// The sighting a body at `truth` makes of a sign at `place`, with the options' noise model.
navstack::SignSighting Sight(const Eigen::Vector3d& truth, const Eigen::Vector2d& place, const std::string& text,
                             const navstack::SignLandmarkOptions& o) {
  const Eigen::Vector2d rb = navstack::SignMeasurement(truth, place, o.head_offset_m);
  navstack::SignSighting s;
  s.text = text;
  s.range_m = rb(0);
  s.bearing_rad = rb(1);
  s.height_m = o.sign_height_m;
  s.range_sd_m = rb(0) * o.plate_size_sd;
  s.bearing_sd_rad = 0.01;
  return s;
}

Eigen::Matrix3d Cov(double sd_m, double sd_rad) {
  return Eigen::Vector3d(sd_m * sd_m, sd_m * sd_m, sd_rad * sd_rad).asDiagonal();
}

TEST(SignMeasurement, JacobiansMatchFiniteDifferences) {
  const Eigen::Vector3d pose(1.0, -0.5, 0.7);
  const Eigen::Vector2d place(4.0, 2.0), head(0.1, 0.05);
  Eigen::Matrix<double, 2, 3> H;
  Eigen::Matrix2d J;
  const Eigen::Vector2d h = navstack::SignMeasurement(pose, place, head, &H, &J);
  const double e = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d p = pose;
    p(i) += e;
    const Eigen::Vector2d d = (navstack::SignMeasurement(p, place, head) - h) / e;
    EXPECT_NEAR(d(0), H(0, i), 1e-5) << "range / pose " << i;
    EXPECT_NEAR(d(1), H(1, i), 1e-5) << "bearing / pose " << i;
  }
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d q = place;
    q(i) += e;
    const Eigen::Vector2d d = (navstack::SignMeasurement(pose, q, head) - h) / e;
    EXPECT_NEAR(d(0), J(0, i), 1e-5);
    EXPECT_NEAR(d(1), J(1, i), 1e-5);
  }
  // The head camera 0.1 m ahead of (1, -0.5) along 0.7 rad.
  const Eigen::Vector2d cam = pose.head<2>() + 0.1 * Eigen::Vector2d(std::cos(0.7), std::sin(0.7)) +
                              0.05 * Eigen::Vector2d(-std::sin(0.7), std::cos(0.7));
  EXPECT_NEAR(h(0), (place - cam).norm(), 1e-12);
}

TEST(SightSign, APlateIsRangedByItsHeightAndBorneByItsColumn) {
  sensors::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  navstack::SignLandmarkOptions o;
  navstack::SignReading r;
  r.text = "605";
  // A 0.19 m plate 3 m ahead, 0.5 m to the left, 0.1 m below the camera.
  r.plate_height_px = 500 * 0.19 / 3.0;
  const double u = 320 - 500 * 0.5 / 3.0, v = 240 + 500 * 0.1 / 3.0;
  r.box_px = cv::Rect(static_cast<int>(std::lround(u - 30)), static_cast<int>(std::lround(v - 16)), 60, 32);
  const std::optional<navstack::SignSighting> s = navstack::SightSign(r, k, o);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->range_m, std::hypot(3.0, 0.5), 0.01);
  EXPECT_NEAR(s->bearing_rad, std::atan2(0.5, 3.0), 0.005);
  EXPECT_NEAR(s->height_m, 1.5, 0.01);
  EXPECT_NEAR(s->range_sd_m, s->range_m * std::hypot(1.0 / r.plate_height_px, 0.08), 1e-9);
  r.text_only = true;
  EXPECT_FALSE(navstack::SightSign(r, k, o).has_value());
}

TEST(FixFromSign, ASignReadAtAKnownRangeFixesAPositionOffAlongTheCorridor) {
  const navstack::SignLandmarkOptions o;
  const auto map = Corridor();
  // Walking along +x in the corridor's middle, 3 m before the sign beside 605 (on its +x side).
  const Eigen::Vector2d sign = map[0].door_m + o.side_offset_m * map[0].along;
  const Eigen::Vector3d truth(sign.x() - 3.0, 1.0, 5 * kDeg);
  const navstack::SignSighting s = Sight(truth, sign, "605", o);
  // The odometry believes the walker 0.4 m further on and 0.2 m off, with a 0.5 m sd (the sign's
  // other side would put the walker 1.5 m back: out of the gate), its heading (0.5 degrees off) to
  // 1 degree, as plan matches keep it. One range and bearing cannot fix three unknowns: what is
  // left is the prior's, so the heading's sd bounds the error (at 3 m, 1 degree is 5 cm).
  const Eigen::Vector3d prior = truth + Eigen::Vector3d(0.4, -0.2, 0.5 * kDeg);
  const navstack::SignFix f = navstack::FixFromSign(prior, Cov(0.5, 1 * kDeg), s, map, o);
  ASSERT_TRUE(f.accepted) << f.reason;
  EXPECT_EQ(f.landmark, 0);
  EXPECT_EQ(f.side, 1);
  EXPECT_LT((f.pose.head<2>() - truth.head<2>()).norm(), 0.12) << f.pose.transpose();
  // The fix is tight along the line of sight (the range: 8 % of 3 m; the prior's sd was 0.5 m).
  const Eigen::Vector2d los = (sign - truth.head<2>()).normalized();
  EXPECT_LT(std::sqrt(los.dot(f.covariance.topLeftCorner<2, 2>() * los)), 0.3);
  EXPECT_LT(std::abs(f.pose(2) - truth(2)), 1 * kDeg);
}

TEST(FixFromSign, TheSideOfTheDoorIsLeftOpenWhenThePoseCannotTell) {
  const navstack::SignLandmarkOptions o;
  const auto map = Corridor();
  const Eigen::Vector2d sign = map[0].door_m - o.side_offset_m * map[0].along;
  const Eigen::Vector3d truth(sign.x() - 2.5, 0.9, 0.0);
  const navstack::SignSighting s = Sight(truth, sign, "605", o);
  // Known to 0.2 m: the side is the one the pose says (the -x side).
  const navstack::SignFix sure = navstack::FixFromSign(truth + Eigen::Vector3d(0.15, 0, 0), Cov(0.2, 2 * kDeg), s, map, o);
  ASSERT_TRUE(sure.accepted) << sure.reason;
  EXPECT_EQ(sure.side, -1);
  // Known to 2 m along the corridor: either side fits; the fix is made at the door's centre with the
  // offset as spread along the wall: across the corridor it is right, along it within the offset,
  // and its covariance says so.
  const Eigen::Vector3d prior = truth + Eigen::Vector3d(1.5, 0.3, 0);
  const navstack::SignFix open = navstack::FixFromSign(prior, Cov(2.0, 2 * kDeg), s, map, o);
  ASSERT_TRUE(open.accepted) << open.reason;
  EXPECT_EQ(open.side, 0);
  EXPECT_LT(std::abs(open.pose.y() - truth.y()), 0.15);
  EXPECT_LT(std::abs(open.pose.x() - truth.x()), o.side_offset_m + 0.15);
  EXPECT_GT(std::sqrt(open.covariance(0, 0)), 0.4);
}

TEST(FixFromSign, NoFixForASightingThatDisagreesOrIsNotADoorSign) {
  const navstack::SignLandmarkOptions o;
  const auto map = Corridor();
  const Eigen::Vector2d sign = map[0].door_m + o.side_offset_m * map[0].along;
  const Eigen::Vector3d truth(sign.x() - 3.0, 1.0, 0.0);
  navstack::SignSighting s = Sight(truth, sign, "605", o);
  // A confident pose 3 m away: the sighting disagrees; the pose is left as it was.
  const Eigen::Vector3d far = truth + Eigen::Vector3d(3.0, 0, 0);
  const navstack::SignFix d = navstack::FixFromSign(far, Cov(0.1, 1 * kDeg), s, map, o);
  EXPECT_FALSE(d.accepted);
  EXPECT_EQ(d.reason, "disagrees with the pose");
  EXPECT_EQ(d.pose, far);
  // A room the plan does not have.
  s.text = "606";
  EXPECT_EQ(navstack::FixFromSign(truth, Cov(0.5, 2 * kDeg), s, map, o).reason, "no such room on the plan");
  // A plate 0.6 m above door-sign height (a landmark sign, a poster).
  s.text = "605";
  s.height_m = o.sign_height_m + 0.6;
  EXPECT_EQ(navstack::FixFromSign(truth, Cov(0.5, 2 * kDeg), s, map, o).reason, "not at a door sign's height");
  // Case is ignored.
  s.height_m = o.sign_height_m;
  auto lower = map;
  lower[0].text = "605a";
  s.text = "605A";
  EXPECT_TRUE(navstack::FixFromSign(truth, Cov(0.5, 2 * kDeg), s, lower, o).accepted);
}

TEST(FixFromSign, TwoDoorsOfTheSameNameThatBothFitGiveNoFix) {
  const navstack::SignLandmarkOptions o;
  auto map = Corridor();
  map[1].text = "605";  // a plan with 605 twice, 4 m apart
  const Eigen::Vector2d sign = map[0].door_m + o.side_offset_m * map[0].along;
  const Eigen::Vector3d truth(sign.x() - 3.0, 1.0, 0.0);
  const navstack::SignSighting s = Sight(truth, sign, "605", o);
  const navstack::SignFix lost = navstack::FixFromSign(truth, Cov(5.0, 10 * kDeg), s, map, o);
  EXPECT_FALSE(lost.accepted);
  EXPECT_EQ(lost.reason.rfind("ambiguous", 0), 0u) << lost.reason;
  // A pose known to 0.3 m tells them apart.
  EXPECT_TRUE(navstack::FixFromSign(truth, Cov(0.3, 2 * kDeg), s, map, o).accepted);
}

TEST(SignLandmarkOptions, BadValuesNameTheField) {
  navstack::SignLandmarkOptions o;
  o.gate_chi2 = 0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("sign_landmarks.gate_chi2"), std::string::npos) << e.what();
  }
}

}  // namespace
