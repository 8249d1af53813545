#include "navstack/fajen_warren.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "common/error.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

struct WalkResult {
  bool reached = false;
  double duration_s = 0.0;
  double y_at_x4_m = 0.0;  // lateral position where the walker crosses x = 4 m
  bool crossed_x4 = false;
  double min_obstacle_distance_m = 1e9;  // centre to centre
  double max_abs_rate_rad_s = 0.0;
};

WalkResult Walk(const FajenWarrenModel& model, double heading_rad, const Eigen::Vector2d& goal,
         const std::vector<Obstacle>& obstacles, double max_s = 30.0, bool stop = false) {
  WalkerState s;
  s.heading_rad = heading_rad;
  WalkResult r;
  const int steps = static_cast<int>(max_s / model.options().step_s);
  for (int i = 0; i < steps && !r.reached; ++i) {
    const double x_before = s.position_m.x();
    r.reached = model.Step(s, goal, obstacles, stop);
    r.duration_s += model.options().step_s;
    r.max_abs_rate_rad_s = std::max(r.max_abs_rate_rad_s, std::abs(s.heading_rate_rad_s));
    if (!r.crossed_x4 && x_before < 4.0 && s.position_m.x() >= 4.0) {
      r.crossed_x4 = true;
      r.y_at_x4_m = s.position_m.y();
    }
    for (const Obstacle& o : obstacles) {
      r.min_obstacle_distance_m =
          std::min(r.min_obstacle_distance_m, (o.position_m - s.position_m).norm());
    }
  }
  return r;
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(-2 * kPi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(1.5 * kPi), -0.5 * kPi, 1e-12);
}

TEST(FajenWarrenOptions, DefaultsArePublishedConstants) {
  FajenWarrenOptions o;
  EXPECT_EQ(o.b, 3.25);
  EXPECT_EQ(o.k_g, 7.50);
  EXPECT_EQ(o.c1, 0.40);
  EXPECT_EQ(o.c2, 0.40);
  EXPECT_EQ(o.k_o, 198.0);
  EXPECT_EQ(o.c3, 6.5);
  EXPECT_EQ(o.c4, 0.8);
  EXPECT_LE(o.step_s, 0.01);
  EXPECT_NO_THROW(o.Validate());
}

TEST(FajenWarrenOptions, ValidateNamesTheField) {
  FajenWarrenOptions o;
  o.step_s = 0.05;
  try {
    FajenWarrenModel m(o);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "fajen_warren.step_s = 0.05: must be in (0, 0.01]");
  }
  o = {};
  o.min_speed_mps = 2.0;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.k_g = std::nan("");
  EXPECT_THROW(o.Validate(), wf::InputError);
}

TEST(FajenWarren, FromAnyInitialHeadingWithin150DegreesReachesGoal8mAway) {
  FajenWarrenModel model;
  for (int deg = -150; deg <= 150; deg += 10) {
    const WalkResult r = Walk(model, deg * kDeg, {8, 0}, {});
    EXPECT_TRUE(r.reached) << "initial heading " << deg << " deg";
    // Turning costs time, but not much: a straight walk takes 8 m / 1.2 m/s plus the slow-down.
    EXPECT_LT(r.duration_s, 12.0) << deg;
  }
}

TEST(FajenWarren, TurnsTowardTheGoalWithoutOvershootingFar) {
  FajenWarrenModel model;
  WalkerState s;
  s.heading_rad = 90 * kDeg;
  double min_heading = 1e9;
  for (int i = 0; i < 300; ++i) {
    model.Step(s, {8, 0}, {}, /*stop=*/true);  // turning in place toward the goal
    min_heading = std::min(min_heading, s.heading_rad);
  }
  EXPECT_NEAR(s.heading_rad, 0.0, 2 * kDeg);
  EXPECT_GT(min_heading, -15 * kDeg);  // the damping keeps the overshoot small
  EXPECT_EQ(s.position_m, Eigen::Vector2d::Zero());
}

TEST(FajenWarren, TurningRateFallsWithGoalDistanceAsTheDistanceTermSays) {
  FajenWarrenModel model;
  const FajenWarrenOptions& o = model.options();
  WalkerState s;  // at the origin, heading +x, not turning
  const double psi = 30 * kDeg;
  double previous_peak = 1e9;
  const double acc_1m = model.HeadingAcceleration(s, {std::cos(psi), std::sin(psi)}, {});
  for (double d : {1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
    const Eigen::Vector2d goal(d * std::cos(psi), d * std::sin(psi));
    // The initial angular acceleration is exactly proportional to exp(-c1 d) + c2.
    const double acc = model.HeadingAcceleration(s, goal, {});
    EXPECT_NEAR(acc, o.k_g * psi * (std::exp(-o.c1 * d) + o.c2), 1e-9);
    EXPECT_NEAR(acc / acc_1m, (std::exp(-o.c1 * d) + o.c2) / (std::exp(-o.c1) + o.c2), 1e-9);
    // The peak turning rate of an in-place turn falls with distance.
    const WalkResult r = Walk(model, 0.0, goal, {}, 2.0, /*stop=*/true);
    EXPECT_LT(r.max_abs_rate_rad_s, previous_peak) << d;
    previous_peak = r.max_abs_rate_rad_s;
  }
  // Far away the term levels off at c2: 16 m and 32 m differ by less than 1 % in stiffness.
  EXPECT_NEAR(model.GoalStiffness(32.0) / model.GoalStiffness(16.0), 1.0, 0.01);
  EXPECT_GT(model.GoalStiffness(1.0) / model.GoalStiffness(8.0), 1.9);
}

TEST(FajenWarren, ObstacleOnTheStraightLineIsDetouredOnTheSideOfTheInitialHeading) {
  FajenWarrenModel model;
  const std::vector<Obstacle> pole = {{{4.0, 0.0}, 0.0}};
  for (double deg : {2.0, 5.0, 10.0, 20.0}) {
    const WalkResult left = Walk(model, deg * kDeg, {8, 0}, pole);
    const WalkResult right = Walk(model, -deg * kDeg, {8, 0}, pole);
    EXPECT_TRUE(left.reached) << deg;
    EXPECT_TRUE(right.reached) << deg;
    ASSERT_TRUE(left.crossed_x4 && right.crossed_x4);
    EXPECT_GT(left.y_at_x4_m, 0.4) << "heading +" << deg << " deg passes left of the pole";
    EXPECT_LT(right.y_at_x4_m, -0.4) << "heading -" << deg << " deg passes right of the pole";
    // A 0.25 m walker keeps clear of the pole.
    EXPECT_GT(left.min_obstacle_distance_m, 0.5) << deg;
    EXPECT_GT(right.min_obstacle_distance_m, 0.5) << deg;
  }
  // Without the pole the same walker would have walked almost straight through it.
  EXPECT_LT(std::abs(Walk(model, 2 * kDeg, {8, 0}, {}).y_at_x4_m), 0.2);
}

TEST(FajenWarren, WalksBetweenTwoObstaclesFormingAGapWiderThan1_5m) {
  FajenWarrenModel model;
  for (double gap : {1.6, 2.0}) {
    const std::vector<Obstacle> posts = {{{4.0, gap / 2}, 0.0}, {{4.0, -gap / 2}, 0.0}};
    for (double deg : {-8.0, -4.0, 0.0, 4.0, 8.0}) {
      const WalkResult r = Walk(model, deg * kDeg, {8, 0}, posts);
      EXPECT_TRUE(r.reached) << gap << " " << deg;
      ASSERT_TRUE(r.crossed_x4);
      EXPECT_LT(std::abs(r.y_at_x4_m), gap / 2 - 0.3) << "gap " << gap << " heading " << deg;
    }
  }
}

TEST(FajenWarren, SlowsDownNearTheGoalAndStopsOnAStopCue) {
  FajenWarrenModel model;
  EXPECT_DOUBLE_EQ(model.SpeedAt(5.0), 1.2);
  EXPECT_DOUBLE_EQ(model.SpeedAt(0.5), 0.6);
  EXPECT_DOUBLE_EQ(model.SpeedAt(0.1), 0.0);
  WalkerState s;
  model.Step(s, {8, 0}, {}, /*stop=*/true);
  EXPECT_EQ(s.speed_mps, 0.0);
  EXPECT_EQ(s.position_m, Eigen::Vector2d::Zero());
}

// Turning on the spot toward a goal 2 m behind (the simulated walker steers to a point its look-ahead
// away), the published model peaks near 200 deg/s; with
// max_turn_on_spot_rad_s (the simulated walker's profile) a stopped walker turns no faster, and a
// walking one is not limited.
TEST(FajenWarren, ATurnOnTheSpotIsNoFasterThanItsLimit) {
  const Eigen::Vector2d behind(-2, 0.01);
  const WalkResult free = Walk(FajenWarrenModel(), 0.0, behind, {}, 3.0, /*stop=*/true);
  EXPECT_GT(free.max_abs_rate_rad_s, 3.0);
  FajenWarrenOptions o;
  o.max_turn_on_spot_rad_s = kPi / 2;
  const FajenWarrenModel limited(o);
  const WalkResult slow = Walk(limited, 0.0, behind, {}, 3.0, /*stop=*/true);
  EXPECT_LE(slow.max_abs_rate_rad_s, kPi / 2 + 1e-12);
  EXPECT_GT(slow.max_abs_rate_rad_s, kPi / 2 - 1e-6);
  // A half turn at 90 deg/s takes at least 2 s: 1.5 s in, the walker has turned at most 135 deg
  // (and, after the model's short spin-up, not much less).
  WalkerState s;
  for (int i = 0; i < 150; ++i) limited.Step(s, behind, {}, /*stop=*/true);
  EXPECT_LE(std::abs(s.heading_rad), 1.5 * kPi / 2 + 1e-9);
  EXPECT_GT(std::abs(s.heading_rad), 1.5 * kPi / 2 - 0.3);
  EXPECT_GT(Walk(limited, 0.0, behind, {}, 3.0, /*stop=*/false).max_abs_rate_rad_s, kPi / 2 + 0.1);
  o.max_turn_on_spot_rad_s = -1;
  EXPECT_THROW(o.Validate(), wf::InputError);
}

TEST(FajenWarren, IntegratorConvergesWithTheStep) {
  FajenWarrenOptions fine;
  fine.step_s = 0.001;
  FajenWarrenModel coarse_model, fine_model(fine);
  const std::vector<Obstacle> pole = {{{4.0, 0.0}, 0.0}};
  const WalkResult a = Walk(coarse_model, 40 * kDeg, {8, 0}, pole);
  const WalkResult b = Walk(fine_model, 40 * kDeg, {8, 0}, pole);
  EXPECT_NEAR(a.y_at_x4_m, b.y_at_x4_m, 0.05);
  EXPECT_NEAR(a.duration_s, b.duration_s, 0.1);
}

TEST(PredictPath, ReachesTheGoalAroundObstaclesAndCuesTheDetour) {
  FajenWarrenModel model;
  WalkerState start;
  start.heading_rad = 5 * kDeg;
  const std::vector<Obstacle> obstacles = {{{3.0, 0.0}, 0.2}};
  const PathPrediction p = PredictPath(model, start, {8, 0}, obstacles);
  EXPECT_EQ(p.status, PathPrediction::Status::kReachedGoal);
  EXPECT_GT(p.min_clearance_m, 0.0);
  EXPECT_NEAR(p.path_m.back().x(), 8.0, 0.3);
  EXPECT_GT(p.length_m, 8.0 - 0.3);
  EXPECT_GT(p.cue_heading_rad, 5 * kDeg);  // the cue leads the walker left, around the obstacle
  EXPECT_LT(p.cue_heading_rad, 60 * kDeg);
  EXPECT_GT(p.path_m.size(), 50u);

  // Without obstacles the cue points at the goal.
  WalkerState facing;
  const PathPrediction straight = PredictPath(model, facing, {8, 0}, {});
  EXPECT_NEAR(straight.cue_heading_rad, 0.0, 1e-9);
  EXPECT_NEAR(straight.duration_s, 8.0 / 1.2, 0.5);
}

TEST(PredictPath, ReportsACollisionAndGivesUp) {
  FajenWarrenModel model;
  WalkerState start;
  // A wide disc dead ahead and heading exactly at it: the symmetric model drives into it.
  const std::vector<Obstacle> disc = {{{3.0, 0.0}, 1.0}};
  EXPECT_EQ(PredictPath(model, start, {8, 0}, disc).status, PathPrediction::Status::kCollided);
  PredictionOptions short_time;
  short_time.max_duration_s = 1.0;
  const PathPrediction p = PredictPath(model, start, {8, 0}, {}, short_time);
  EXPECT_EQ(p.status, PathPrediction::Status::kGaveUp);
  EXPECT_NEAR(p.duration_s, 1.0, 0.011);
  short_time.sample_every_steps = 0;
  EXPECT_THROW(PredictPath(model, start, {8, 0}, {}, short_time), wf::InputError);
}

}  // namespace
}  // namespace navstack

namespace navstack {
namespace {

TEST(VectorMath, PairsMatchTheScalarFunctionsWithinAFewUlp) {
  std::vector<double> xs, ys, args;
  for (int i = -2000; i <= 2000; ++i) {
    for (double r : {1e-6, 0.3, 1.0, 7.0, 1e4}) {
      const double a = i * kPi / 2000.0 + 1e-7 * (i % 7);
      xs.push_back(r * std::cos(a));
      ys.push_back(r * std::sin(a));
      args.push_back(-0.01 * i - 1e-3 * r);
    }
  }
  // Axes and signed zeros too; odd n exercises the scalar tail.
  for (auto [y, x] : {std::pair{0.0, 1.0}, {0.0, -1.0}, {1.0, 0.0}, {-1.0, 0.0}, {-0.0, -1.0},
                      {0.5, 0.5}}) {
    xs.push_back(x);
    ys.push_back(y);
    args.push_back(0.0);
  }
  const int n = static_cast<int>(xs.size());
  ASSERT_EQ(n % 2, 1);
  std::vector<double> psi(n), e(n);
  internal::Atan2Pairs(ys.data(), xs.data(), psi.data(), n);
  internal::ExpPairs(args.data(), e.data(), n);
  double max_atan = 0.0, max_exp = 0.0;
  for (int i = 0; i < n; ++i) {
    max_atan = std::max(max_atan, std::abs(psi[i] - std::atan2(ys[i], xs[i])));
    max_exp = std::max(max_exp, std::abs(e[i] - std::exp(args[i])) / std::exp(args[i]));
  }
  EXPECT_LE(max_atan, 1e-15);
  EXPECT_LE(max_exp, 1e-15);
}

// The model as first written (std::atan2, WrapAngle on every difference, norms recomputed): the
// optimised Step must follow it.
bool ReferenceStep(const FajenWarrenOptions& o, WalkerState& s, const Eigen::Vector2d& goal,
                   const std::vector<Obstacle>& obstacles) {
  const double theta = s.heading_rad;
  double acc = -o.b * s.heading_rate_rad_s;
  const Eigen::Vector2d to_goal = goal - s.position_m;
  const double d_g = to_goal.norm();
  if (d_g > o.goal_tolerance_m) {
    acc -= o.k_g * (std::exp(-o.c1 * d_g) + o.c2) *
           WrapAngle(theta - std::atan2(to_goal.y(), to_goal.x()));
  }
  for (const Obstacle& ob : obstacles) {
    const Eigen::Vector2d to_ob = ob.position_m - s.position_m;
    const double d_o = std::max(0.0, to_ob.norm() - ob.radius_m);
    const double diff = WrapAngle(theta - std::atan2(to_ob.y(), to_ob.x()));
    acc += o.k_o * diff * std::exp(-o.c3 * std::abs(diff) - o.c4 * d_o);
  }
  s.heading_rate_rad_s += o.step_s * acc;
  s.heading_rad = WrapAngle(s.heading_rad + o.step_s * s.heading_rate_rad_s);
  double v = o.speed_mps;
  if (d_g <= o.goal_tolerance_m) {
    v = 0;
  } else if (o.slow_down_m > 0 && d_g < o.slow_down_m) {
    v = std::max(o.min_speed_mps, o.speed_mps * d_g / o.slow_down_m);
  }
  s.speed_mps = v;
  s.position_m += o.step_s * v * Eigen::Vector2d(std::cos(s.heading_rad), std::sin(s.heading_rad));
  return (goal - s.position_m).norm() <= o.goal_tolerance_m;
}

TEST(FajenWarren, OptimisedStepFollowsTheReferenceModelWithin1e9) {
  const FajenWarrenModel model;
  // 11 obstacles: more than one block of 8, an odd count in the last block.
  std::vector<Obstacle> obstacles = {{{2.0, 0.6}, 0.2}, {{4.0, -0.5}, 0.3}, {{5.5, 0.4}, 0.2},
                                     {{7.0, -0.3}, 0.25}, {{8.5, 0.5}, 0.2}};
  for (int i = 0; i < 6; ++i) obstacles.push_back({{-4.0 + 2.5 * i, 3.0 + 0.3 * i}, 0.1 * i});
  double worst = 0.0;
  for (double h0 : {-150.0, -60.0, 0.0, 20.0, 179.0}) {
    for (const Eigen::Vector2d& goal : {Eigen::Vector2d(10, 0), Eigen::Vector2d(-3, 6)}) {
      WalkerState a, b;
      a.heading_rad = b.heading_rad = h0 * kDeg;
      for (int i = 0; i < 3000; ++i) {
        const bool ra = model.Step(a, goal, obstacles);
        const bool rb = ReferenceStep(model.options(), b, goal, obstacles);
        ASSERT_EQ(ra, rb) << "step " << i;
        worst = std::max({worst, (a.position_m - b.position_m).norm(),
                          std::abs(WrapAngle(a.heading_rad - b.heading_rad)),
                          std::abs(a.heading_rate_rad_s - b.heading_rate_rad_s)});
        if (ra) break;
      }
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(FajenWarren, SpeedScaleSlowsTheWalkButNotTheSteering) {
  const FajenWarrenModel model;
  WalkerState full, half;
  full.heading_rad = half.heading_rad = 0.5;
  model.Step(full, {8, 0}, {}, false);
  model.Step(half, {8, 0}, {}, false, 0.5);
  EXPECT_NEAR(half.speed_mps, 0.5 * full.speed_mps, 1e-12);
  EXPECT_EQ(half.heading_rate_rad_s, full.heading_rate_rad_s);
}

}  // namespace
}  // namespace navstack
