// PlanMatcher: the likelihood grid and its max-pooled levels against brute force, branch and bound
// against exhaustive search (same pose, a small fraction of the candidates), known offsets
// recovered while tracking and globally, a symmetric corridor reported as two modes of equal score,
// a generated plan's image matched by a scan of its true walls, and the messages of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/localization/plan_matcher.h"
#include "worlds/plan_generator.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPx = 0.05;  // metres per plan pixel in the synthetic plans

double AngleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

// A filled wall rectangle [x0, x1] x [y0, y1] in plan metres on a mask of `kPx` pixels.
void Wall(cv::Mat* mask, double x0, double y0, double x1, double y1) {
  const int H = mask->rows;
  const cv::Point a(static_cast<int>(std::lround(x0 / kPx)),
                    H - 1 - static_cast<int>(std::lround(y0 / kPx)));
  const cv::Point b(static_cast<int>(std::lround(x1 / kPx)),
                    H - 1 - static_cast<int>(std::lround(y1 / kPx)));
  cv::rectangle(*mask, a, b, cv::Scalar(255), cv::FILLED);
}

// 12 m x 9 m: an L-shaped corridor (y < 3 along the bottom, x > 9 up the right side) with two doors
// into the rooms above it and one into the right-hand wing, a pillar and an alcove that break its
// symmetry.
cv::Mat LShapedPlan() {
  cv::Mat m(180, 240, CV_8UC1, cv::Scalar(0));
  const double t = 0.1;
  Wall(&m, 0, 0, 12, t);  // outer walls
  Wall(&m, 0, 9 - t, 12, 9);
  Wall(&m, 0, 0, t, 9);
  Wall(&m, 12 - t, 0, 12, 9);
  Wall(&m, 0, 3, 2, 3 + t);  // corridor's upper wall, doors at x 2-3 and 6-7
  Wall(&m, 3, 3, 6, 3 + t);
  Wall(&m, 7, 3, 9, 3 + t);
  Wall(&m, 9, 3, 9 + t, 5);  // the wing's wall, a door at y 5-6
  Wall(&m, 9, 6, 9 + t, 9);
  Wall(&m, 4.5, 3, 4.5 + t, 9);  // between the two rooms
  Wall(&m, 5.0, 1.3, 5.4, 1.7);  // a pillar
  Wall(&m, 10.5, 0, 11.0, 0.8);  // an alcove's side
  return m;
}

// 20 m x 2 m, closed at both ends, doors at x 4.5-5.5 and 15.45-16.45 on both sides: the same
// under a half turn about its centre.
cv::Mat SymmetricCorridor() {
  cv::Mat m(60, 420, CV_8UC1, cv::Scalar(0));
  // Pixel-exact: u <-> 419 - u, v <-> 59 - v.
  const double t = 0.1, y0 = 0.5, y1 = 2.45;
  for (double y : {y0, y1 - t}) {
    Wall(&m, 0.5, y, 4.5, y + t);
    Wall(&m, 5.5, y, 15.45, y + t);
    Wall(&m, 16.45, y, 20.45, y + t);
  }
  Wall(&m, 0.5, y0, 0.5 + t, y1);
  Wall(&m, 20.45 - t, y0, 20.45, y1);
  return m;
}

PlanMatcher MakeMatcher(const cv::Mat& mask, const PlanMatcherOptions& o = {}) {
  return PlanMatcher(PlanGrid(mask, kPx), o);
}

TEST(PlanGrid, LikelihoodFallsOffAsAGaussianOfTheWallDistance) {
  cv::Mat m(40, 100, CV_8UC1, cv::Scalar(0));
  m.col(50).setTo(255);      // a one-pixel wall at x = 2.5 m
  const PlanGrid g(m, kPx);  // 5 cm cells, sigma 0.1 m
  EXPECT_EQ(g.cols(), 100);
  EXPECT_EQ(g.rows(), 40);
  EXPECT_EQ(g.Value(50, 10), PlanGrid::kMaxValue);
  EXPECT_NEAR(g.Likelihood(52, 10), std::exp(-0.5), 1e-4);  // 0.1 m: one sigma
  EXPECT_NEAR(g.Likelihood(47, 20), std::exp(-0.15 * 0.15 / 0.02), 1e-4);
  EXPECT_EQ(g.Value(60, 10), 0);  // 0.5 m: exp(-12.5) rounds to 0
  EXPECT_EQ(g.Value(-1, 10), 0);  // beyond the grid
  EXPECT_EQ(g.CellOf({2.5, 0.5}), Eigen::Vector2i(50, 10));
  EXPECT_NEAR(g.CellCentre(50, 10).x(), 2.5, 1e-12);

  // 10 cm cells on 5 cm pixels: each cell takes the nearest of its four pixels.
  PlanGridOptions o;
  o.cell_size_m = 0.1;
  const PlanGrid coarse(m, kPx, o);
  EXPECT_EQ(coarse.cols(), 50);
  EXPECT_EQ(coarse.Value(25, 5), PlanGrid::kMaxValue);                 // pixels 50-51
  EXPECT_NEAR(coarse.Likelihood(26, 5), std::exp(-0.5), 1e-4);         // pixel 52 is nearest
  EXPECT_NEAR(coarse.Likelihood(24, 5), std::exp(-0.5 * 0.25), 1e-4);  // pixel 49: 0.05 m
}

TEST(PlanMatcher, MaxPooledLevelsAreTheWindowMaximum) {
  std::mt19937 rng(7);
  cv::Mat m(37, 53, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < 40; ++i) {
    m.at<uint8_t>(static_cast<int>(rng() % 37), static_cast<int>(rng() % 53)) = 255;
  }
  PlanMatcherOptions o;
  o.branch_and_bound_depth = 4;
  const PlanMatcher matcher = MakeMatcher(m, o);
  const PlanGrid& g = matcher.grid();
  long checked = 0;
  for (int d = 0; d <= 4; ++d) {
    const int w = 1 << d;
    for (int iy = -w - 1; iy < g.rows() + 2; ++iy) {
      for (int ix = -w - 1; ix < g.cols() + 2; ++ix) {
        uint16_t want = 0;
        for (int j = 0; j < w; ++j) {
          for (int i = 0; i < w; ++i) want = std::max(want, g.Value(ix + i, iy + j));
        }
        ASSERT_EQ(matcher.MaxPooled(d, ix, iy), want)
            << "depth " << d << " cell " << ix << "," << iy;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5 * 53 * 37);
}

TEST(PlanMatcher, RecoversAKnownOffsetWhileTracking) {
  const cv::Mat plan = LShapedPlan();
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{3.7, 1.6, 0.3};
  const PlanScan scan = RayCastScan(plan, kPx, truth, 2 * kPi, 360, 6.0);
  ASSERT_GT(scan.points_m.size(), 300u);
  // A prior 0.99 m and 10 degrees off; window +-1 m, +-20 degrees.
  const Pose2 prior{truth.x_m + 0.7, truth.y_m - 0.7, truth.theta_rad + 10 * kPi / 180};
  const PlanMatch r = matcher.Match(scan, prior, {1.0, 20 * kPi / 180}, 0.5);
  ASSERT_TRUE(r.found);
  std::printf(
      "tracking: pose (%.3f, %.3f, %.4f) truth (%.3f, %.3f, %.4f) score %.4f step %.4f rad,"
      " %ld of %ld candidates scored (%.2f %%)\n",
      r.pose.x_m, r.pose.y_m, r.pose.theta_rad, truth.x_m, truth.y_m, truth.theta_rad, r.score,
      r.angular_step_rad, r.candidates_scored, r.candidates_total,
      100.0 * r.candidates_scored / r.candidates_total);
  EXPECT_LE(std::abs(r.pose.x_m - truth.x_m), 0.05);
  EXPECT_LE(std::abs(r.pose.y_m - truth.y_m), 0.05);
  EXPECT_LE(AngleDiff(r.pose.theta_rad, truth.theta_rad), r.angular_step_rad);
  EXPECT_GT(r.score, 0.9);
  EXPECT_NEAR(matcher.Score(scan, r.pose), r.score, 0.02);
  // The spread: a sharp peak, a few cells and steps at most.
  EXPECT_GT(r.spread(0, 0), 0);
  EXPECT_LT(std::sqrt(r.spread(0, 0)), 0.1);
  EXPECT_LT(std::sqrt(r.spread(1, 1)), 0.1);
  EXPECT_LT(std::sqrt(r.spread(2, 2)), 3 * r.angular_step_rad);
  // Deterministic.
  const PlanMatch again = matcher.Match(scan, prior, {1.0, 20 * kPi / 180}, 0.5);
  EXPECT_EQ(again.pose.x_m, r.pose.x_m);
  EXPECT_EQ(again.pose.theta_rad, r.pose.theta_rad);
  EXPECT_EQ(again.candidates_scored, r.candidates_scored);
  // No pose puts every point on a wall cell (score 1): not found, the prior kept.
  const PlanMatch none = matcher.Match(scan, prior, {1.0, 20 * kPi / 180}, 1.0);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.pose.x_m, prior.x_m);
  EXPECT_TRUE(none.modes.empty());
}

TEST(PlanMatcher, BranchAndBoundEqualsExhaustiveOnAFractionOfTheCandidates) {
  const cv::Mat plan = LShapedPlan();
  for (int num_modes : {1, 2}) {
    const PlanMatcher matcher = MakeMatcher(plan);
    const Pose2 truths[] = {{3.7, 1.6, 0.3}, {10.4, 6.0, -1.9}, {7.5, 2.2, 2.8}, {1.5, 6.0, 0.0}};
    const Pose2 offsets[] = {
        {0.7, -0.7, 0.17}, {-0.5, 0.8, -0.3}, {0.3, 0.3, 0.1}, {-0.9, -0.2, 0.25}};
    for (int i = 0; i < 4; ++i) {
      const Pose2& t = truths[i];
      // A waist camera's view: 120 degrees ahead, 5 m.
      const PlanScan scan = RayCastScan(plan, kPx, t, 120 * kPi / 180, 240, 5.0);
      ASSERT_GT(scan.points_m.size(), 100u);
      const Pose2 prior{t.x_m + offsets[i].x_m, t.y_m + offsets[i].y_m,
                        t.theta_rad + offsets[i].theta_rad};
      const SearchWindow w{1.0, 20 * kPi / 180};
      const PlanMatch bb = matcher.Match(scan, prior, w, 0.3, num_modes);
      const PlanMatch ex = matcher.MatchExhaustive(scan, prior, w, 0.3, num_modes);
      ASSERT_TRUE(ex.found);
      ASSERT_TRUE(bb.found);
      EXPECT_EQ(bb.pose.x_m, ex.pose.x_m) << "pose " << i;
      EXPECT_EQ(bb.pose.y_m, ex.pose.y_m) << "pose " << i;
      EXPECT_EQ(bb.pose.theta_rad, ex.pose.theta_rad) << "pose " << i;
      EXPECT_EQ(bb.score, ex.score) << "pose " << i;
      EXPECT_EQ(ex.candidates_scored, ex.candidates_total);
      EXPECT_EQ(bb.candidates_total, ex.candidates_total);
      const double fraction = static_cast<double>(bb.candidates_scored) / bb.candidates_total;
      std::printf(
          "modes %d pose %d: score %.4f, branch and bound scored %ld of %ld (%.2f %%), "
          "error %.3f m %.4f rad\n",
          num_modes, i, bb.score, bb.candidates_scored, bb.candidates_total, 100 * fraction,
          std::hypot(bb.pose.x_m - t.x_m, bb.pose.y_m - t.y_m),
          AngleDiff(bb.pose.theta_rad, t.theta_rad));
      // One mode: the bound is the best score; under 5 % of the candidates, except for pose 1,
      // which looks down the wing between two long walls, so the score's peak is flat along them
      // and more candidates bound above it. Two modes: the bound is the runner-up's, a poor pose
      // this close, so more is searched.
      const double limit = num_modes == 1 ? (i == 1 ? 0.08 : 0.05) : 0.15;
      EXPECT_LT(fraction, limit) << "pose " << i;
      // The score's peak lies near the truth (a narrow view of a few walls: within a few cells).
      EXPECT_LE(std::hypot(bb.pose.x_m - t.x_m, bb.pose.y_m - t.y_m), 0.15) << "pose " << i;
      EXPECT_LE(AngleDiff(bb.pose.theta_rad, t.theta_rad), 4 * bb.angular_step_rad) << "pose " << i;
    }
  }
}

TEST(PlanMatcher, GlobalSearchFindsThePoseAnywhereOnTheLPlan) {
  const cv::Mat plan = LShapedPlan();
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{10.3, 4.4, 2.0};
  const PlanScan scan = RayCastScan(plan, kPx, truth, 2 * kPi, 360, 6.0);
  const PlanMatch r = matcher.MatchGlobal(scan, 0.5);
  ASSERT_TRUE(r.found);
  std::printf(
      "global: pose (%.3f, %.3f, %.4f) score %.4f runner-up %.4f, %ld of %ld candidates "
      "(%.3f %%), %d rotations, depth %d\n",
      r.pose.x_m, r.pose.y_m, r.pose.theta_rad, r.score, r.runner_up_score, r.candidates_scored,
      r.candidates_total, 100.0 * r.candidates_scored / r.candidates_total, r.rotations, r.depth);
  EXPECT_LE(std::abs(r.pose.x_m - truth.x_m), 0.05);
  EXPECT_LE(std::abs(r.pose.y_m - truth.y_m), 0.05);
  EXPECT_LE(AngleDiff(r.pose.theta_rad, truth.theta_rad), r.angular_step_rad);
  // The angular step from the farthest point: it moves by one cell per step.
  double range = 0;
  for (const Eigen::Vector2d& p : scan.points_m) range = std::max(range, p.norm());
  EXPECT_EQ(
      r.rotations,
      static_cast<int>(std::ceil(2 * kPi / std::acos(1 - 0.05 * 0.05 / (2 * range * range)))));
  EXPECT_NEAR(r.angular_step_rad * range, 0.05, 1e-4);
  // Unambiguous: whatever else scores is well below.
  EXPECT_LT(r.runner_up_score, 0.85 * r.score);
  EXPECT_LT(r.candidates_scored, 0.01 * r.candidates_total);
}

TEST(PlanMatcher, SymmetricCorridorGivesTwoModesOfEqualScore) {
  const cv::Mat plan = SymmetricCorridor();
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{7.0, 1.5, 0.2};
  const double cx = (plan.cols - 1) * kPx / 2, cy = (plan.rows - 1) * kPx / 2;
  const Pose2 mirror{2 * cx - truth.x_m, 2 * cy - truth.y_m, truth.theta_rad + kPi};
  const PlanScan scan = RayCastScan(plan, kPx, truth, 2 * kPi, 360, 8.0);
  const PlanMatch r = matcher.MatchGlobal(scan, 0.5);
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.modes.size(), 2u);
  std::printf("symmetric: mode 0 (%.3f, %.3f, %.3f) %.4f, mode 1 (%.3f, %.3f, %.3f) %.4f\n",
              r.modes[0].pose.x_m, r.modes[0].pose.y_m, r.modes[0].pose.theta_rad, r.modes[0].score,
              r.modes[1].pose.x_m, r.modes[1].pose.y_m, r.modes[1].pose.theta_rad,
              r.modes[1].score);
  EXPECT_GT(r.runner_up_score / r.score, 0.98);
  // One mode is the truth, the other its half turn.
  auto near = [&](const Pose2& p, const Pose2& q) {
    return std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) <= 0.075 &&
           AngleDiff(p.theta_rad, q.theta_rad) <= 2 * r.angular_step_rad;
  };
  const bool straight = near(r.modes[0].pose, truth) && near(r.modes[1].pose, mirror);
  const bool crossed = near(r.modes[0].pose, mirror) && near(r.modes[1].pose, truth);
  EXPECT_TRUE(straight || crossed);
}

// A view along a straight corridor without doors: every shift along it scores the same, so the
// match keeps the prior's position along it (the nearest of the tied poses), finds the position
// across it and the heading, and its spread shows the flat direction.
TEST(PlanMatcher, FeaturelessCorridorKeepsThePriorAlongItAndSaysSo) {
  cv::Mat plan(60, 700, CV_8UC1, cv::Scalar(0));  // 35 m x 3 m
  Wall(&plan, 0.5, 0.5, 34.5, 0.6);
  Wall(&plan, 0.5, 2.4, 34.5, 2.5);
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{17.0, 1.3, 0.05};
  const PlanScan scan = RayCastScan(plan, kPx, truth, 120 * kPi / 180, 240, 5.0);
  const Pose2 prior{17.4, 1.6, -0.1};
  const PlanMatch r = matcher.Match(scan, prior, {1.0, 20 * kPi / 180}, 0.5);
  const PlanMatch ex = matcher.MatchExhaustive(scan, prior, {1.0, 20 * kPi / 180}, 0.5);
  ASSERT_TRUE(r.found);
  std::printf(
      "featureless: pose (%.3f, %.3f, %.4f) score %.4f spread sd (%.3f, %.3f) m %.4f rad, "
      "%ld of %ld\n",
      r.pose.x_m, r.pose.y_m, r.pose.theta_rad, r.score, std::sqrt(r.spread(0, 0)),
      std::sqrt(r.spread(1, 1)), std::sqrt(r.spread(2, 2)), r.candidates_scored,
      r.candidates_total);
  EXPECT_NEAR(r.pose.x_m, prior.x_m, 1e-9);
  EXPECT_LE(std::abs(r.pose.y_m - truth.y_m), 0.05);
  EXPECT_LE(AngleDiff(r.pose.theta_rad, truth.theta_rad), r.angular_step_rad);
  EXPECT_EQ(r.pose.x_m, ex.pose.x_m);
  EXPECT_EQ(r.pose.y_m, ex.pose.y_m);
  EXPECT_EQ(r.pose.theta_rad, ex.pose.theta_rad);
  // Along: the whole +-3-cell neighbourhood ties (sd 0.1 m, plus the cell's own); across: sharp.
  EXPECT_GT(std::sqrt(r.spread(0, 0)), 0.1);
  EXPECT_LT(std::sqrt(r.spread(1, 1)), 0.05);
  EXPECT_GT(r.spread(0, 0), 4 * r.spread(1, 1));
  EXPECT_LT(r.candidates_scored, 0.05 * r.candidates_total);
}

// A generated plan (worlds::GeneratePlan): its image's dark ink (walls, door leaves and arcs, text)
// is the map; the scan is cast against its true walls only, as the camera would see them.
TEST(PlanMatcher, MatchesAScanOfTheTrueWallsAgainstAGeneratedPlanImage) {
  worlds::PlanGeneratorOptions go;
  go.seed = 3;
  go.layout = "L";
  go.rooms = 10;
  const worlds::GeneratedPlan plan = worlds::GeneratePlan(go);
  const double s = plan.truth.scale_m_per_px;
  cv::Mat grey, ink;
  cv::cvtColor(plan.clean, grey, cv::COLOR_BGR2GRAY);
  ink = grey < 128;
  cv::Mat walls(plan.clean.size(), CV_8UC1, cv::Scalar(0));
  for (const worlds::WallSegment& w : plan.truth.walls) {
    const Eigen::Vector2d d = (w.p1_px - w.p0_px).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    const Eigen::Vector2d h = n * (0.5 * w.thickness_px);
    std::vector<cv::Point> quad;
    const Eigen::Vector2d corners[] = {w.p0_px + h, w.p1_px + h, w.p1_px - h, w.p0_px - h};
    for (const Eigen::Vector2d& p : corners) {
      quad.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    }
    cv::fillConvexPoly(walls, quad, cv::Scalar(255));
  }
  PlanGridOptions gopt;
  gopt.cell_size_m = 0.05;
  const PlanMatcher matcher(PlanGrid(ink, s, gopt));
  ASSERT_GE(plan.truth.graph_nodes.size(), 6u);
  int tried = 0;
  for (size_t i = 0; i < 3; ++i) {  // three corridor nodes spread over the graph
    const worlds::GraphNode& node = plan.truth.graph_nodes[i * plan.truth.graph_nodes.size() / 3];
    const Eigen::Vector2d xy = plan.truth.PixelToWorld(node.px);
    const Pose2 truth{xy.x() + 0.1, xy.y() - 0.1, 0.4 + tried};
    const PlanScan scan = RayCastScan(walls, s, truth, 180 * kPi / 180, 360, 5.0);
    const Pose2 prior{truth.x_m - 0.6, truth.y_m + 0.5, truth.theta_rad - 8 * kPi / 180};
    const PlanMatch r = matcher.Match(scan, prior, {1.0, 20 * kPi / 180}, 0.3);
    ASSERT_TRUE(r.found) << "node " << node.id;
    std::printf(
        "generated L plan, node %d (%s): error (%.3f, %.3f) m %.4f rad, score %.3f at truth "
        "%.3f, spread sd (%.3f, %.3f) m %.4f rad, %ld of %ld\n",
        node.id, node.kind.c_str(), r.pose.x_m - truth.x_m, r.pose.y_m - truth.y_m,
        AngleDiff(r.pose.theta_rad, truth.theta_rad), r.score, matcher.Score(scan, truth),
        std::sqrt(r.spread(0, 0)), std::sqrt(r.spread(1, 1)), std::sqrt(r.spread(2, 2)),
        r.candidates_scored, r.candidates_total);
    // The true walls are drawn about a pixel off the ink's edge, and a half view at a door sees
    // little more than the corridor's wall: within 4 cells and 5 steps.
    EXPECT_LE(std::hypot(r.pose.x_m - truth.x_m, r.pose.y_m - truth.y_m), 0.2)
        << "node " << node.id;
    EXPECT_LE(AngleDiff(r.pose.theta_rad, truth.theta_rad), 5 * r.angular_step_rad)
        << "node " << node.id;
    ++tried;
  }
  EXPECT_EQ(tried, 3);
}

TEST(PlanMatcher, ZeroWeightPointsAreIgnored) {
  const cv::Mat plan = LShapedPlan();
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{3.7, 1.6, 0.3};
  PlanScan scan = RayCastScan(plan, kPx, truth, 120 * kPi / 180, 240, 5.0);
  const Pose2 prior{4.0, 1.2, 0.4};
  const PlanMatch clean = matcher.Match(scan, prior, {1.0, 0.35}, 0.3);
  scan.weights.assign(scan.points_m.size(), 2.0);
  for (int i = 0; i < 50; ++i) {
    scan.points_m.emplace_back(1.0 + 0.03 * i, -1.5);  // clutter, weighted out
    scan.weights.push_back(0.0);
  }
  const PlanMatch weighted = matcher.Match(scan, prior, {1.0, 0.35}, 0.3);
  ASSERT_TRUE(clean.found);
  ASSERT_TRUE(weighted.found);
  EXPECT_EQ(weighted.pose.x_m, clean.pose.x_m);
  EXPECT_EQ(weighted.pose.y_m, clean.pose.y_m);
  EXPECT_NEAR(weighted.score, clean.score, 1e-12);
}

TEST(PlanMatcher, LocalGridScanKeepsOnePointPerCell) {
  const std::vector<Eigen::Vector2d> pts = {{1.01, 0.02},  {1.03, 0.04}, {1.04, 0.01},
                                            {-0.01, 0.02}, {NAN, 1.0},   {2.0, -0.5}};
  const PlanScan s = LocalGridScan(pts, 0.05);
  ASSERT_EQ(s.points_m.size(), 3u);
  EXPECT_TRUE(s.weights.empty());
  // Row by row from the lowest y: (2.0, -0.5) first, then cell (-1, 0), then cell (20, 0).
  EXPECT_NEAR(s.points_m[0].x(), 2.0, 1e-12);
  EXPECT_NEAR(s.points_m[1].x(), -0.01, 1e-12);
  EXPECT_NEAR(s.points_m[2].x(), (1.01 + 1.03 + 1.04) / 3, 1e-12);
  EXPECT_NEAR(s.points_m[2].y(), (0.02 + 0.04 + 0.01) / 3, 1e-12);
  const PlanScan w = LocalGridScan(pts, 0.05, true);
  ASSERT_EQ(w.weights.size(), 3u);
  EXPECT_EQ(w.weights[2], 3.0);
  EXPECT_EQ(w.weights[0], 1.0);
  // A ray-cast scan of 3600 beams binned to 5 cm cells matches as well as the full one.
  const cv::Mat plan = LShapedPlan();
  const PlanMatcher matcher = MakeMatcher(plan);
  const Pose2 truth{3.7, 1.6, 0.3};
  const PlanScan dense = RayCastScan(plan, kPx, truth, 2 * kPi, 3600, 6.0);
  const PlanScan binned = LocalGridScan(dense.points_m, 0.05);
  EXPECT_LT(binned.points_m.size(), dense.points_m.size() / 3);
  const PlanMatch r = matcher.Match(binned, {4.2, 1.1, 0.4}, {1.0, 0.35}, 0.5);
  ASSERT_TRUE(r.found);
  EXPECT_LE(std::hypot(r.pose.x_m - truth.x_m, r.pose.y_m - truth.y_m), 0.075);
  EXPECT_LE(AngleDiff(r.pose.theta_rad, truth.theta_rad), r.angular_step_rad);
}

// A window of nothing: the prior alone is scored, exactly as Score scores it. A stray point 40 m
// away counts as max_range_m (10 m) for the angular step; with weight 0 it does not count at all.
TEST(PlanMatcher, EmptyWindowScoresThePriorAndFarPointsDoNotShrinkTheStep) {
  const cv::Mat plan = LShapedPlan();
  const PlanMatcher matcher = MakeMatcher(plan);
  PlanScan scan = RayCastScan(plan, kPx, {3.7, 1.6, 0.3}, 2 * kPi, 360, 5.0);
  const Pose2 prior{3.75, 1.55, 0.31};
  const PlanMatch r = matcher.Match(scan, prior, {0, 0}, 0);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.candidates_total, 1);
  EXPECT_EQ(r.pose.x_m, prior.x_m);
  EXPECT_EQ(r.pose.theta_rad, prior.theta_rad);
  EXPECT_EQ(r.score, matcher.Score(scan, prior));
  const double step5 = matcher.Match(scan, prior, {0.1, 0.1}, 0).angular_step_rad;
  scan.points_m.emplace_back(40.0, 0.0);
  const double step10 = matcher.Match(scan, prior, {0.1, 0.1}, 0).angular_step_rad;
  EXPECT_NEAR(step10, std::acos(1 - 0.05 * 0.05 / (2 * 10.0 * 10.0)), 1e-12);
  EXPECT_GT(step5, 1.9 * step10);
  scan.weights.assign(scan.points_m.size(), 1.0);
  scan.weights.back() = 0;
  EXPECT_EQ(matcher.Match(scan, prior, {0.1, 0.1}, 0).angular_step_rad, step5);
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const wf::InputError& e) {
    return e.what();
  }
  return "(no wf::InputError)";
}

TEST(PlanMatcher, BadInputIsNamed) {
  const cv::Mat plan = LShapedPlan();
  PlanGridOptions go;
  go.cell_size_m = 0;
  EXPECT_EQ(Message([&] { PlanGrid(plan, kPx, go); }),
            "plan_grid.cell_size_m = 0: must be in (0.005, 1]");
  EXPECT_EQ(Message([&] { PlanGrid(plan, -1); }), "plan_grid.m_per_px = -1: must be > 0");
  EXPECT_EQ(Message([&] { PlanGrid(plan, 5.0); }),
            "plan_grid: 24000 x 18000 cells of 0.05 m: must be at most 2^24 cells (a coarser "
            "cell_size_m)");
  EXPECT_EQ(Message([&] { PlanGrid(cv::Mat(), kPx); }), "plan_grid: the wall mask is empty");
  EXPECT_EQ(
      Message([&] { PlanGrid(cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0)), kPx); }),
      "plan_grid: the wall mask has 3 channel(s) of depth 0: must be CV_8UC1 (nonzero = wall)");
  EXPECT_EQ(Message([&] { PlanGrid(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), kPx); }),
            "plan_grid: the wall mask has no wall pixel: must mark the walls nonzero");
  PlanMatcherOptions mo;
  mo.spread_score_drop = 2;
  EXPECT_EQ(Message([&] { PlanMatcher(PlanGrid(plan, kPx), mo); }),
            "plan_matcher.spread_score_drop = 2: must be in [0, 1]");
  mo = {};
  mo.max_range_m = 0;
  EXPECT_EQ(Message([&] { PlanMatcher(PlanGrid(plan, kPx), mo); }),
            "plan_matcher.max_range_m = 0: must be in (0, 100]");
  mo = {};
  mo.branch_and_bound_depth = 13;
  EXPECT_EQ(Message([&] { PlanMatcher(PlanGrid(plan, kPx), mo); }),
            "plan_matcher.branch_and_bound_depth = 13: must be in [0, 12]");
  const PlanMatcher matcher = MakeMatcher(plan);
  PlanScan scan;
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 0.5); }),
            "plan_match.scan.points_m: empty: must hold at least one point");
  scan.points_m = {{1, 0}, {2, 0}};
  scan.weights = {1};
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 0.5); }),
            "plan_match.scan.weights: 1 weights for 2 points: must be empty or one per point");
  scan.weights = {1, -1};
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 0.5); }),
            "plan_match.scan.weights[1] = -1: must be finite and >= 0");
  scan.weights = {0, 0};
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 0.5); }),
            "plan_match.scan.weights (sum) = 0: must be > 0");
  scan.weights.clear();
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 1.5); }),
            "plan_match.min_score = 1.5: must be in [0, 1]");
  EXPECT_EQ(Message([&] { matcher.MatchGlobal(scan, 0.5, 0); }),
            "plan_match.num_modes = 0: must be in [1, 16]");
  EXPECT_EQ(Message([&] {
              matcher.Match(scan, {}, {-1, 0.1}, 0.5);
            }),
            "plan_match.window.linear_m = -1: must be in [0, 1000]");
  EXPECT_EQ(Message([&] {
              matcher.Match(scan, {}, {1, 4}, 0.5);
            }),
            "plan_match.window.angular_rad = 4: must be in [0, pi]");
  EXPECT_EQ(Message([&] {
              matcher.Match(scan, {NAN, 0, 0}, {}, 0.5);
            }),
            "plan_match.prior.x_m = nan: must be finite");
  EXPECT_EQ(Message([&] {
              LocalGridScan({{1, 0}}, 0);
            }),
            "local_grid.cell_m = 0: must be in (0, 1]");
  scan.points_m[1].y() = INFINITY;
  EXPECT_EQ(Message([&] { matcher.Match(scan, {}, {}, 0.5); }),
            "plan_match.scan.points_m[1] = (2, inf): must be finite");
}

}  // namespace
}  // namespace navstack
