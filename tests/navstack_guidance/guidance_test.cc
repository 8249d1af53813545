#include "navstack/guidance.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "common/error.h"

namespace navstack {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

constexpr double kDeg = M_PI / 180.0;

PoseEstimate At(double x, double y, double heading_rad = 0.0) {
  PoseEstimate p;
  p.position_m = {x, y};
  p.heading_rad = heading_rad;
  p.valid = true;
  return p;
}

PerceivedObstacle Circle(double x, double y, double r, double extent_m) {
  PerceivedObstacle o;
  o.circle = {{x, y}, r};
  o.component_extent_m = extent_m;
  return o;
}

// A straight corridor along +x, walls at y = +-wall_y (pieces every 0.2 m, seen as long components),
// and one object.
std::vector<PerceivedObstacle> Corridor(double left_wall_y, double right_wall_y, const PerceivedObstacle& object) {
  std::vector<PerceivedObstacle> out{object};
  for (double x = 0.5; x < 8.0; x += 0.2) {
    out.push_back(Circle(x, left_wall_y, 0.1, 5.0));
    out.push_back(Circle(x, right_wall_y, 0.1, 5.0));
  }
  return out;
}

std::vector<GuidanceGoal> StraightRoute() {
  return {{{-1.0, 0.0}, "start", 0.0}, {{10.0, 0.0}, "arrive at 605", 11.0}};
}

bool Has(const GuidanceStep& s, Outcome o) {
  for (const GuidanceEvent& e : s.events) {
    if (e.outcome == o) return true;
  }
  return false;
}

// The fail-safe: a pose the localizer is not sure of stops the walker (said once) after
// uncertain_after_s, cues resume (said once) when it is sure again; never sure for
// uncertain_give_up_s ends the route.
TEST(Guidance, AnUnsurePoseStopsTheWalkerUntilItIsSureAgain) {
  Guidance g(StraightRoute(), {});
  const GuidanceOptions& o = g.options();
  PoseEstimate p = At(1.0, 0.0);
  GuidanceStep s = g.Update(p, {}, nanoseconds(0));
  EXPECT_FALSE(s.request.stop);
  p.confidence = 0.3;  // below min_confidence
  s = g.Update(p, {}, milliseconds(100));
  EXPECT_FALSE(s.uncertain) << "a moment's doubt does not stop the walker";
  EXPECT_FALSE(s.request.stop);
  s = g.Update(p, {}, milliseconds(100 + static_cast<int>(1000 * o.uncertain_after_s)));
  EXPECT_TRUE(s.uncertain);
  EXPECT_TRUE(s.request.stop);
  ASSERT_TRUE(Has(s, Outcome::kPositionUncertain));
  for (const GuidanceEvent& e : s.events) {
    if (e.outcome == Outcome::kPositionUncertain) {
      EXPECT_TRUE(e.stop_belt);
    }
  }
  s = g.Update(p, {}, milliseconds(1500));
  EXPECT_TRUE(s.request.stop);
  EXPECT_FALSE(Has(s, Outcome::kPositionUncertain)) << "said once";
  // Back above min_confidence but below resume_confidence: still held (hysteresis).
  p.confidence = 0.5 * (o.min_confidence + o.resume_confidence);
  EXPECT_TRUE(g.Update(p, {}, milliseconds(1600)).request.stop);
  p.confidence = 0.9;
  s = g.Update(p, {}, milliseconds(1700));
  EXPECT_TRUE(Has(s, Outcome::kPositionFound));
  EXPECT_FALSE(s.uncertain);
  EXPECT_FALSE(s.request.stop);
  // Invalid (the odometry lost) counts as not sure; for uncertain_give_up_s: cannot continue.
  p.valid = false;
  s = g.Update(p, {}, milliseconds(2000));
  const auto give_up = milliseconds(2000 + static_cast<int>(1000 * o.uncertain_give_up_s));
  s = g.Update(p, {}, give_up - milliseconds(100));
  EXPECT_TRUE(s.uncertain);
  EXPECT_FALSE(g.finished());
  s = g.Update(p, {}, give_up);
  EXPECT_TRUE(Has(s, Outcome::kCannotContinue));
  EXPECT_TRUE(g.finished());
}

// With a covariance: a pose unsure only along a corridor leg still guides while the goal is well
// beyond that doubt; unsure across the leg or in heading, or with the goal within the doubt, it stops.
// A start from a spoken label: the pose is not sure from the first frame. Nothing is cued from it;
// the walker is held ("Please wait"), then asked to turn around on the spot (the turn-around
// pattern until the estimate has turned, then the stop pattern again), and set off with a cue they
// can feel once the pose is sure.
TEST(Guidance, AStartFromALabelHoldsLooksAroundAndSetsOffWithACue) {
  Guidance g(StraightRoute(), {});
  const GuidanceOptions& o = g.options();
  PoseEstimate p = At(1.0, 0.0, 0.0);
  p.confidence = 0.05;
  p.covariance = Eigen::Vector3d(9.0, 9.0, M_PI * M_PI).asDiagonal();
  GuidanceStep s = g.Update(p, {}, milliseconds(0));
  EXPECT_TRUE(s.uncertain);
  EXPECT_TRUE(s.request.stop) << "no grace at the start";
  ASSERT_TRUE(Has(s, Outcome::kPositionUncertain));
  EXPECT_EQ(s.events.front().message, "Please wait. I am finding where you are.");
  s = g.Update(p, {}, milliseconds(static_cast<int>(1000 * o.look_around_after_s) - 100));
  EXPECT_TRUE(s.request.stop);
  EXPECT_FALSE(Has(s, Outcome::kLookAround));
  s = g.Update(p, {}, milliseconds(static_cast<int>(1000 * o.look_around_after_s)));
  ASSERT_TRUE(Has(s, Outcome::kLookAround));
  EXPECT_FALSE(s.request.stop);
  EXPECT_GT(std::abs(s.request.heading_error_rad), 170 * kDeg) << "the turn-around pattern";
  // Half way round: still turning; round (within turn_done_deg): held again, once only.
  p.heading_rad = M_PI / 2;
  s = g.Update(p, {}, milliseconds(2500));
  EXPECT_FALSE(s.request.stop);
  EXPECT_GT(std::abs(s.request.heading_error_rad), 170 * kDeg);
  p.heading_rad = M_PI - 10 * kDeg;
  s = g.Update(p, {}, milliseconds(3000));
  EXPECT_TRUE(s.request.stop);
  // Still not sure: look around again, after look_around_after_s more of the hold, round to 0.
  ASSERT_EQ(o.look_arounds, 2);
  s = g.Update(p, {}, milliseconds(static_cast<int>(2000 * o.look_around_after_s)));
  ASSERT_TRUE(Has(s, Outcome::kLookAround));
  EXPECT_FALSE(s.request.stop);
  p.heading_rad = 5 * kDeg;
  EXPECT_TRUE(g.Update(p, {}, milliseconds(5500)).request.stop);
  s = g.Update(p, {}, milliseconds(9000));
  EXPECT_TRUE(s.request.stop) << "at most look_arounds times";
  EXPECT_FALSE(Has(s, Outcome::kLookAround));
  // Found, facing the goal (+x): the walker, halted, gets a cue at least resume_cue_deg to the
  // side (a silent belt would leave them standing) until they have moved off.
  p = At(1.0, 0.0, 0.0);
  s = g.Update(p, {}, milliseconds(9100));
  EXPECT_TRUE(Has(s, Outcome::kPositionFound));
  EXPECT_FALSE(s.request.stop);
  EXPECT_GE(std::abs(s.request.heading_error_rad), o.resume_cue_deg * kDeg - 1e-9);
  s = g.Update(At(1.5, 0.0, 0.0), {}, milliseconds(9600));
  EXPECT_LT(std::abs(s.request.heading_error_rad), 10 * kDeg) << "moving: the cue is the plain one again";
}

// On the way too: a walker held (a contact left the odometry lost, or its view is one wall) is
// asked to look around after look_around_after_s of the hold. An estimate that does not turn (the
// odometry lost the turn) ends the look after look_around_max_s; each new hold may look again.
TEST(Guidance, AWalkerHeldOnTheWayLooksAroundAndALookTheEstimateMissesEnds) {
  Guidance g(StraightRoute(), {});
  const GuidanceOptions& o = g.options();
  PoseEstimate p = At(1.0, 0.0, 0.0);
  GuidanceStep s = g.Update(p, {}, milliseconds(0));
  ASSERT_FALSE(s.uncertain);
  p.valid = false;  // lost from 100 ms
  const int held_ms = 100 + static_cast<int>(1000 * o.uncertain_after_s);
  s = g.Update(p, {}, milliseconds(100));
  s = g.Update(p, {}, milliseconds(held_ms));
  ASSERT_TRUE(s.uncertain);
  EXPECT_TRUE(s.request.stop);
  s = g.Update(p, {}, milliseconds(100 + static_cast<int>(1000 * o.look_around_after_s)));
  ASSERT_TRUE(Has(s, Outcome::kLookAround));
  const int look_ms = 100 + static_cast<int>(1000 * o.look_around_after_s);
  EXPECT_FALSE(g.Update(p, {}, milliseconds(look_ms + static_cast<int>(1000 * o.look_around_max_s) - 100)).request.stop)
      << "still turning: the estimate has not turned";
  EXPECT_TRUE(g.Update(p, {}, milliseconds(look_ms + static_cast<int>(1000 * o.look_around_max_s))).request.stop)
      << "a look the estimate missed ends";
  // Found: on the way again; a later hold looks around again.
  p.valid = true;
  s = g.Update(p, {}, milliseconds(12000));
  EXPECT_TRUE(Has(s, Outcome::kPositionFound));
  p.valid = false;
  g.Update(p, {}, milliseconds(12100));
  g.Update(p, {}, milliseconds(12100 + held_ms));
  s = g.Update(p, {}, milliseconds(12100 + static_cast<int>(1000 * o.look_around_after_s)));
  EXPECT_TRUE(Has(s, Outcome::kLookAround));
}

// A frame or two not sure on the way: no cue from them (the belt is left silent, not stopped), and
// a heading known to no better than max_heading_sd_deg is not sure whatever the confidence says.
TEST(Guidance, AMomentsDoubtLeavesTheBeltSilentAndAnUnsureHeadingIsNotSure) {
  Guidance g(StraightRoute(), {});
  PoseEstimate p = At(1.0, 0.5, 0.0);  // off the line: the plain cue turns the walker back onto it
  p.covariance = Eigen::Vector3d(0.01, 0.01, std::pow(2 * kDeg, 2)).asDiagonal();
  GuidanceStep s = g.Update(p, {}, milliseconds(0));
  ASSERT_FALSE(s.unsure);
  p.covariance = Eigen::Vector3d(0.01, 0.01, std::pow(20 * kDeg, 2)).asDiagonal();  // confidence still 1
  s = g.Update(p, {}, milliseconds(100));
  EXPECT_TRUE(s.unsure);
  EXPECT_FALSE(s.uncertain);
  EXPECT_FALSE(s.request.stop);
  EXPECT_EQ(s.request.heading_error_rad, 0.0) << "silent";
  s = g.Update(p, {}, milliseconds(700));
  EXPECT_TRUE(s.uncertain) << "held after uncertain_after_s";
}

TEST(Guidance, APoseUnsureOnlyAlongTheLegGuidesWhileTheGoalIsFarBeyondTheDoubt) {
  auto run = [](double sd_along, double sd_across, double sd_heading_deg, double x) {
    Guidance g(StraightRoute(), {});
    PoseEstimate p = At(x, 0.0);
    p.confidence = 0.3;
    p.covariance = Eigen::Vector3d(sd_along * sd_along, sd_across * sd_across,
                                   std::pow(sd_heading_deg * kDeg, 2)).asDiagonal();
    GuidanceStep s;
    for (int k = 0; k <= 20; ++k) s = g.Update(p, {}, milliseconds(100 * k));
    return s.uncertain;
  };
  EXPECT_FALSE(run(1.0, 0.1, 2.0, 1.0));  // 9 m to the goal, 3 sd = 3 m
  EXPECT_TRUE(run(1.0, 0.5, 2.0, 1.0));   // across the corridor
  EXPECT_TRUE(run(1.0, 0.1, 15.0, 1.0));  // heading
  EXPECT_TRUE(run(2.0, 0.1, 2.0, 5.0));   // 5 m to the goal, 3 sd = 6 m
}

// The estimate jumps back along the route (the localizer found the kidnapped walker): guidance
// starts again from the leg nearest the new place instead of steering from the old leg's state.
TEST(Guidance, AnEstimateThatJumpsStartsGuidanceAfreshFromTheNearestLeg) {
  const std::vector<GuidanceGoal> route = {{{-1.0, 0.0}, "start", 0.0},
                                           {{6.0, 0.0}, "turn left", 7.0},
                                           {{6.0, 6.0}, "arrive at 605", 13.0}};
  Guidance g(route, {});
  GuidanceStep s;
  for (int k = 0; k <= 60; ++k) s = g.Update(At(0.1 * k, 0.0, 0.0), {}, milliseconds(100 * k));
  // Past the turn and up the second leg.
  for (int k = 1; k <= 20; ++k) s = g.Update(At(6.0, 0.1 * k, M_PI / 2), {}, milliseconds(6000 + 100 * k));
  EXPECT_EQ(s.goal_index, 2);
  // Found 5 m back on the first leg, facing along it: the goal is the turn again, cued ahead.
  s = g.Update(At(1.0, 0.0, 0.0), {}, milliseconds(8100));
  s = g.Update(At(1.1, 0.0, 0.0), {}, milliseconds(8200));
  EXPECT_EQ(s.goal_index, 1);
  EXPECT_LT(std::abs(s.cue_heading_rad), 15 * kDeg);
}

TEST(Guidance, PassesAnObjectBesideAWallOnTheSideWithMoreRoom) {
  // The object sits right of the line (y = -0.3); the right wall is close to it (0.15 m gap), the
  // left one far: the walker is sent left.
  Guidance g(StraightRoute(), {});
  const auto obstacles = Corridor(0.85, -0.85, Circle(3.0, -0.3, 0.3, 0.6));
  GuidanceStep s = g.Update(At(0, 0), obstacles, nanoseconds(0));
  EXPECT_GE(s.obstacles_in_way, 1);
  EXPECT_TRUE(s.predicted);
  EXPECT_GT(s.cue_heading_rad, 3 * kDeg);
  // Mirrored: the object left of the line goes round on the right.
  Guidance h(StraightRoute(), {});
  s = h.Update(At(0, 0), Corridor(0.85, -0.85, Circle(3.0, 0.3, 0.3, 0.6)), nanoseconds(0));
  EXPECT_LT(s.cue_heading_rad, -3 * kDeg);
}

TEST(Guidance, AnObjectOnTheLineGoesToTheWiderGap) {
  // Centred object, the left wall much closer than the right one: right.
  Guidance g(StraightRoute(), {});
  const GuidanceStep s = g.Update(At(0, 0), Corridor(0.75, -1.6, Circle(3.0, 0.0, 0.3, 0.6)), nanoseconds(0));
  EXPECT_LT(s.cue_heading_rad, -3 * kDeg);
}

TEST(Guidance, WallsAreNotInTheWay) {
  Guidance g(StraightRoute(), {});
  const GuidanceStep s = g.Update(At(0, 0), Corridor(0.85, -0.85, Circle(30.0, 5.0, 0.1, 0.2)), nanoseconds(0));
  EXPECT_EQ(s.obstacles_in_way, 0);
  EXPECT_FALSE(s.predicted);
  EXPECT_NEAR(s.cue_heading_rad, 0.0, 2 * kDeg);
}

TEST(Guidance, NoProgressEndsWithCannotContinue) {
  GuidanceOptions o;
  o.stuck_s = 6.0;
  Guidance g(StraightRoute(), {}, o);
  bool failed = false;
  double failed_at_s = 0;
  for (int i = 0; i <= 300 && !failed; ++i) {  // 10 s at 30 Hz, standing still
    const nanoseconds t = std::chrono::duration_cast<nanoseconds>(milliseconds(i * 1000 / 30));
    const GuidanceStep s = g.Update(At(0, 0), {}, t);
    if (Has(s, Outcome::kCannotContinue)) {
      failed = true;
      failed_at_s = i / 30.0;
      EXPECT_TRUE(s.request.stop);
    }
  }
  EXPECT_TRUE(failed);
  EXPECT_TRUE(g.failed());
  EXPECT_EQ(g.outcome(), Outcome::kCannotContinue);
  EXPECT_NEAR(failed_at_s, 6.0, 0.1);
}

TEST(Guidance, AWalkerStandingStillIsSteeredBackBeforeGivingUp) {
  // Pinned 0.6 m off the leg: after stuck_recover_s the cue points back toward the leg (right).
  Guidance g(StraightRoute(), {});
  GuidanceStep s = g.Update(At(1.5, 0.0), {}, nanoseconds(0));  // set off on the leg (no jump from there)
  for (int i = 1; i <= 120; ++i) {  // 4 s
    s = g.Update(At(2.0, 0.6), {}, std::chrono::duration_cast<nanoseconds>(milliseconds(i * 1000 / 30)));
  }
  EXPECT_FALSE(g.failed());
  EXPECT_LT(s.cue_heading_rad, -30 * kDeg);
}

TEST(Guidance, ArrivesOnlyWhenStandingStillNearTheGoal) {
  Guidance g(StraightRoute(), {});
  // Walking through the arrival circle: stopped, not yet arrived.
  GuidanceStep s = g.Update(At(9.3, 0), {}, nanoseconds(0));
  s = g.Update(At(9.5, 0), {}, milliseconds(100));
  EXPECT_TRUE(s.request.stop);
  EXPECT_FALSE(g.arrived());
  // Still, within arrive_m + slack: arrived.
  s = g.Update(At(9.6, 0), {}, milliseconds(200));
  s = g.Update(At(9.6, 0), {}, milliseconds(300));
  EXPECT_TRUE(g.arrived());
  EXPECT_EQ(g.outcome(), Outcome::kArrived);
  EXPECT_TRUE(Has(s, Outcome::kArrived));
  EXPECT_EQ(s.events.back().message, "You have arrived at 605");
}

TEST(Guidance, AWalkerOnTheLegIntoTheFirstGoalIsGuidedToIt) {
  // The route starts at an exit label 4 m behind the first turn; the walker stands on that leg.
  const std::vector<GuidanceGoal> goals = {{{4.0, 0.0}, "turn left", 4.0}, {{4.0, 5.0}, "arrive at 605", 9.0}};
  Guidance with_start(goals, {}, {}, Eigen::Vector2d(-0.5, 0.0));
  GuidanceStep s = with_start.Update(At(1.0, 0.05), {}, nanoseconds(0));
  EXPECT_EQ(s.goal_index, 0);
  EXPECT_LT(std::abs(s.cue_heading_rad), 5 * kDeg);
  // Without the route's start the first leg is goal 0 to 1: the walker would be cued across the
  // corner, towards (4, 5), at about 59 degrees.
  Guidance without(goals, {});
  s = without.Update(At(1.0, 0.05), {}, nanoseconds(0));
  EXPECT_EQ(s.goal_index, 1);
  EXPECT_GT(s.cue_heading_rad, 45 * kDeg);
}

TEST(Guidance, AnOvershootingWalkerIsCuedBack) {
  Guidance g(StraightRoute(), {});
  GuidanceStep s = g.Update(At(9.3, 0), {}, nanoseconds(0));
  s = g.Update(At(9.5, 0), {}, milliseconds(100));  // inside arrive_m: stop
  s = g.Update(At(11.2, 0), {}, milliseconds(1500));  // carried 1.2 m past by a late reaction
  s = g.Update(At(11.2, 0), {}, milliseconds(1600));  // and now standing
  EXPECT_FALSE(g.arrived());
  EXPECT_FALSE(s.request.stop);
  EXPECT_GT(std::abs(s.cue_heading_rad), 150 * kDeg);  // back toward x = 10
}

TEST(Guidance, AWalledUpDoorIsNoRoute) {
  // Route: in front of the door, the door at (2, 0), the room beyond (+x). A wall across the door.
  std::vector<GuidanceGoal> goals{{{-1.0, 0.0}, "in front of the door of 605", 0.0},
                                  {{2.0, 0.0}, "door of 605", 3.0},
                                  {{4.0, 0.0}, "arrive at 605", 5.0}};
  Guidance g(goals, {});
  std::vector<PerceivedObstacle> wall;
  for (double y = -1.0; y <= 1.0; y += 0.2) wall.push_back(Circle(2.0, y, 0.15, 3.0));
  bool no_route = false;
  for (int i = 0; i < 20 && !no_route; ++i) {
    const GuidanceStep s = g.Update(At(0.5, 0), wall, milliseconds(i * 33));
    no_route = Has(s, Outcome::kNoRoute);
  }
  EXPECT_TRUE(no_route);
  EXPECT_TRUE(g.failed());
  EXPECT_EQ(g.outcome(), Outcome::kNoRoute);
  // An open door (the same wall with a 0.9 m gap) is not.
  Guidance open(goals, {});
  std::vector<PerceivedObstacle> jambs;
  for (double y = -1.0; y <= 1.0; y += 0.2) {
    if (std::abs(y) > 0.5) jambs.push_back(Circle(2.0, y, 0.15, 3.0));
  }
  for (int i = 0; i < 20; ++i) open.Update(At(0.5, 0), jambs, milliseconds(i * 33));
  EXPECT_FALSE(open.failed());
}

// Two frames 0.1 s apart of a walker moving at `speed_mps` along `heading_rad` to (x, y).
GuidanceStep Moving(Guidance& g, double x, double y, double heading_rad, double speed_mps, nanoseconds t,
                    const std::vector<PerceivedObstacle>& seen = {}) {
  const double d = 0.1 * speed_mps;
  g.Update(At(x - d * std::cos(heading_rad), y - d * std::sin(heading_rad), heading_rad), seen, t);
  return g.Update(At(x, y, heading_rad), seen, t + milliseconds(100));
}

TEST(Guidance, DriftTowardAWallIsCorrectedBeforeTheWalkerGetsThere) {
  // On the leg's line but heading 12 deg toward the left wall at 1.2 m/s: over the reaction time
  // (1.3 s) that is 0.32 m of drift, so the cue turns the walker back now, beyond the belt's
  // deadband + hysteresis (15 deg); a bearing to a point on the line would ask for only 12 deg,
  // which the belt does not convey.
  Guidance g(StraightRoute(), {});
  const GuidanceStep s = Moving(g, 2.0, 0.0, 12 * kDeg, 1.2, nanoseconds(0));
  EXPECT_LT(s.request.heading_error_rad, -18 * kDeg);
  // Standing there, nothing drifts: the cue asks for little more than the heading back.
  Guidance h(StraightRoute(), {});
  const GuidanceStep t = Moving(h, 2.0, 0.0, 12 * kDeg, 0.0, nanoseconds(0));
  EXPECT_GT(t.request.heading_error_rad, -14 * kDeg);
}

TEST(Guidance, ThePassLaneIsHeldUntilTheBodyIsPastTheObject) {
  // The object right of the leg leaves 0.9 m on the left: the lane runs through that gap's middle,
  // clear of the object by more than 0.1 m of body edge.
  Guidance g(StraightRoute(), {});
  const auto seen = Corridor(0.9, -0.9, Circle(6.0, -0.3, 0.3, 0.6));
  const GuidanceStep ahead = Moving(g, 3.0, 0.0, 0.0, 1.2, nanoseconds(0), seen);
  EXPECT_GT(ahead.cue_heading_rad, 10 * kDeg);  // move over to the left
  // Walking the lane (y = 0.4: 0.15 m of body edge from the object's edge) level with the object,
  // which the camera no longer sees: keep straight on, do not turn back toward the leg.
  const GuidanceStep beside = Moving(g, 6.0, 0.4, 0.0, 1.2, milliseconds(2500));
  EXPECT_NEAR(beside.cue_heading_rad, 0.0, 4 * kDeg);
  // Once the body is past it (0.3 + 0.25 + 0.2 m beyond its centre), back toward the leg.
  const GuidanceStep past = Moving(g, 6.9, 0.4, 0.0, 1.2, milliseconds(3300));
  EXPECT_LT(past.cue_heading_rad, -5 * kDeg);
}

TEST(Guidance, LandmarkSidesFollowTheRouteNotTheLineToTheGoal) {
  // West along y = 0, then a sharp turn south into a room's door at (5, -0.9). Room 602's door at
  // (5.5, 0.9) is on the north wall: on the right of a walker going west, even when it is passed
  // while the line to the current goal (the south door) points across the corridor.
  std::vector<GuidanceGoal> goals{{{10.0, 0.0}, "start", 0.0},
                                  {{5.0, 0.0}, "turn left", 5.0},
                                  {{5.0, -0.9}, "arrive at 616", 5.9}};
  std::vector<GuidanceLandmark> landmarks{{"door", "602", 4.5, Eigen::Vector2d(5.5, 0.9)}};
  Guidance g(goals, landmarks);
  g.Update(At(10.0, 0.0, M_PI), {}, nanoseconds(0));
  const GuidanceStep s = g.Update(At(5.2, 0.0, M_PI), {}, milliseconds(4000));
  ASSERT_TRUE(Has(s, Outcome::kLandmarkPassed));
  bool said = false;
  for (const GuidanceEvent& e : s.events) said |= e.message == "Passing room 602 on your right";
  EXPECT_TRUE(said);
}

TEST(Guidance, OptionsAreValidated) {
  GuidanceOptions o;
  o.stuck_recover_s = 30.0;  // > stuck_s
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.wall_margin_m = -0.1;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.reaction_s = -0.5;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.max_approach_deg = 0.0;
  EXPECT_THROW(o.Validate(), wf::InputError);
}

}  // namespace
}  // namespace navstack
