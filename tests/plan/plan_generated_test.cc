// The parser on generated plans with exact truth (worlds::GeneratePlan): every room found and read,
// every door associated with its room, and a long route that passes the same doors as the truth's.
// Small plans (10 rooms) keep the test short; the full figures come from `wayfinder plan eval`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "navstack/plan_parser.h"
#include "navstack/route.h"
#include "scenarios/plan_eval.h"
#include "worlds/plan_generator.h"

namespace {

struct Case {
  unsigned seed;
  const char* layout;
  const char* style;
  bool snapshot;
};

class GeneratedPlan : public ::testing::TestWithParam<Case> {};

std::vector<std::string> DoorsPassed(const navstack::Route& r) {
  std::vector<std::string> out;
  for (const auto& l : r.landmarks) {
    if (l.kind == "door") out.push_back(l.label);
  }
  return out;
}

TEST_P(GeneratedPlan, RoomsReadDoorsAssociatedAndRouteAgrees) {
  const Case c = GetParam();
  worlds::PlanGeneratorOptions o;
  o.seed = c.seed;
  o.layout = c.layout;
  o.wall_style = c.style;
  o.rooms = 10;
  o.snapshot = c.snapshot;
  const worlds::GeneratedPlan plan = worlds::GeneratePlan(o);
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(plan.image);
  std::mt19937 rng(1);
  scenarios::PlanEvalOptions eo;
  eo.route_pairs = 0;
  const scenarios::PlanScore s = scenarios::ScoreAgainstTruth("case", plan.truth, parse, eo, rng);
  std::string missed;
  for (const auto& m : s.missed) missed += " " + m;
  std::string wrong;
  for (const auto& w : s.wrong) wrong += " " + w;
  EXPECT_EQ(s.found_rooms, s.truth_rooms) << "missed:" << missed;
  EXPECT_TRUE(s.wrong.empty()) << "not in truth:" << wrong;
  if (c.snapshot) return;  // doors and routes: clean plans (snapshots are scored by plan eval)
  EXPECT_EQ(s.associated_doors, s.truth_doors);
  double sum = 0, worst = 0;
  for (double e : s.anchor_error_m) sum += e, worst = std::max(worst, e);
  ASSERT_FALSE(s.anchor_error_m.empty());
  EXPECT_LT(sum / s.anchor_error_m.size(), 0.25) << "mean anchor error, metres";
  EXPECT_LT(worst, 0.8) << "worst anchor error, metres";

  // The route between the two rooms whose doors lie farthest apart passes most of the doors the route
  // on the truth's corridor graph passes, those in the same order, and is as long within 8 % (the
  // parser's graph runs along the skeleton of the free corridor, the truth's along its centre line).
  const worlds::Room* a = nullptr;
  const worlds::Room* b = nullptr;
  double far = -1;
  for (const worlds::Room& x : plan.truth.rooms) {
    for (const worlds::Room& y : plan.truth.rooms) {
      const worlds::Door* dx = plan.truth.FindDoor(x.door_id);
      const worlds::Door* dy = plan.truth.FindDoor(y.door_id);
      if (dx && dy && (dx->anchor_px - dy->anchor_px).norm() > far) far = (dx->anchor_px - dy->anchor_px).norm(), a = &x, b = &y;
    }
  }
  ASSERT_NE(a, nullptr);
  const navstack::Schema truth_schema = scenarios::TruthSchema(plan.truth);
  const navstack::Route rt = navstack::PlanRoute(truth_schema, a->label, b->label);
  const navstack::Route rp = navstack::PlanRoute(parse.schema, a->label, b->label);
  ASSERT_TRUE(rt.ok()) << rt.message;
  ASSERT_TRUE(rp.ok()) << rp.message;
  const std::vector<std::string> ours = DoorsPassed(rp), theirs = DoorsPassed(rt);
  std::vector<std::string> common;
  for (const std::string& d : theirs) {
    if (std::find(ours.begin(), ours.end(), d) != ours.end()) common.push_back(d);
  }
  std::vector<std::string> ours_common;
  for (const std::string& d : ours) {
    if (std::find(common.begin(), common.end(), d) != common.end()) ours_common.push_back(d);
  }
  EXPECT_EQ(ours_common, common) << a->label << " -> " << b->label << ": doors passed out of order";
  EXPECT_GE(common.size(), 0.75 * theirs.size()) << a->label << " -> " << b->label << ": doors missed";
  EXPECT_NEAR(rp.length_px, rt.length_px, 0.08 * rt.length_px);
  EXPECT_EQ(rp.goals.back().label, b->label);
}

// Pixels of `r`'s path (node to node, every half pixel) that lie inside a truth wall's ink, shrunk by
// a pixel so that a path grazing a wall face does not count.
int PathPixelsInWalls(const navstack::Schema& schema, const navstack::Route& r,
                      const worlds::PlanTruth& truth) {
  int inside = 0;
  for (size_t k = 1; k < r.node_path.size(); ++k) {
    const Eigen::Vector2d a = schema.nodes()[r.node_path[k - 1]].px,
                          b = schema.nodes()[r.node_path[k]].px;
    const int n = static_cast<int>(std::ceil(2 * (b - a).norm())) + 1;
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
      for (const worlds::WallSegment& w : truth.walls) {
        const Eigen::Vector2d u = w.p1_px - w.p0_px;
        const double len = u.norm(), t = (p - w.p0_px).dot(u / len);
        const double off = std::abs((p - w.p0_px).x() * u.y() - (p - w.p0_px).y() * u.x()) / len;
        if (t > 1 && t < len - 1 && off < 0.5 * w.thickness_px - 1) {
          ++inside;
          break;
        }
      }
    }
  }
  return inside;
}

// The loop floor of the long-route scenario: a lift open to the corridor behind a thin wall, and
// the stairwell beside it. Routes from the EXIT to every room stay in the corridor: none crosses a
// wall (a closing of the hallway mask once joined the lift's space to the corridor through its
// wall) or runs through the lift; between rooms they are as long as the truth's within 4 % on
// average (the skeleton bends into door recesses) and 20 % at worst.
TEST(GeneratedPlanRoutes, StayOffWallsAndOutOfTheLiftAndStairs) {
  worlds::PlanGeneratorOptions o;
  o.seed = 2;
  o.layout = "loop";
  o.rooms = 20;
  const worlds::GeneratedPlan plan = worlds::GeneratePlan(o);
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(plan.image);
  const navstack::Schema truth_schema = scenarios::TruthSchema(plan.truth);
  int routes = 0, compared = 0;
  double sum_error = 0, worst_error = 0;  // relative length error against the truth's route
  std::vector<std::string> starts = {"EXIT"};
  for (const worlds::Room& a : plan.truth.rooms) starts.push_back(a.label);
  for (const std::string& from : starts) {
    for (const worlds::Room& b : plan.truth.rooms) {
      if (from == b.label || (from != "EXIT" && from > b.label)) continue;
      const std::string what = from + " -> " + b.label;
      const navstack::Route rp = navstack::PlanRoute(parse.schema, from, b.label);
      ASSERT_TRUE(rp.ok()) << what << ": " << rp.message;
      EXPECT_EQ(PathPixelsInWalls(parse.schema, rp, plan.truth), 0) << what;
      if (from != "EXIT") {  // the truth's graph has no EXIT node
        const navstack::Route rt = navstack::PlanRoute(truth_schema, from, b.label);
        ASSERT_TRUE(rt.ok()) << what << ": " << rt.message;
        const double e = std::abs(rp.length_px - rt.length_px) / rt.length_px;
        sum_error += e, worst_error = std::max(worst_error, e), ++compared;
      }
      ++routes;
    }
  }
  EXPECT_EQ(routes, 20 + 20 * 19 / 2);  // from the EXIT to each room, and between rooms
  EXPECT_LT(sum_error / compared, 0.04) << "mean relative length error";
  EXPECT_LT(worst_error, 0.20) << "worst relative length error";
  std::printf("%d routes between rooms: length error mean %.3f, worst %.3f\n", compared,
              sum_error / compared, worst_error);
}

// Every pair of rooms routes, on the corridor, as long as the truth's route within 5 % on average
// and 25 % at worst. The README's example floor (seed 7, L, 30 rooms: opposite doors swinging out
// closed the corridor between 603 and 604, once "not connected") and one plan of each other layout
// and wall style.
struct RouteCase {
  unsigned seed;
  const char* layout;
  const char* style;
  int rooms;
};
class GeneratedPlanAllPairs : public ::testing::TestWithParam<RouteCase> {};

TEST_P(GeneratedPlanAllPairs, EveryRoomPairRoutesOffTheWalls) {
  const RouteCase c = GetParam();
  worlds::PlanGeneratorOptions o;
  o.seed = c.seed;
  o.layout = c.layout;
  o.wall_style = c.style;
  o.rooms = c.rooms;
  const worlds::GeneratedPlan plan = worlds::GeneratePlan(o);
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(plan.image);
  const navstack::Schema truth_schema = scenarios::TruthSchema(plan.truth);
  int pairs = 0;
  double sum_error = 0, worst_error = 0;
  std::string worst;
  for (const worlds::Room& a : plan.truth.rooms) {
    for (const worlds::Room& b : plan.truth.rooms) {
      if (a.label >= b.label) continue;
      const std::string what = a.label + " -> " + b.label;
      const navstack::Route rp = navstack::PlanRoute(parse.schema, a.label, b.label);
      ASSERT_TRUE(rp.ok()) << what << ": " << rp.message;
      EXPECT_EQ(PathPixelsInWalls(parse.schema, rp, plan.truth), 0) << what;
      const navstack::Route rt = navstack::PlanRoute(truth_schema, a.label, b.label);
      ASSERT_TRUE(rt.ok()) << what << ": " << rt.message;
      const double e = std::abs(rp.length_px - rt.length_px) / rt.length_px;
      sum_error += e, ++pairs;
      if (e > worst_error) worst_error = e, worst = what;
    }
  }
  EXPECT_EQ(pairs, c.rooms * (c.rooms - 1) / 2);
  EXPECT_LT(sum_error / pairs, 0.05) << "mean relative length error";
  EXPECT_LT(worst_error, 0.25) << "worst relative length error, " << worst;
}

INSTANTIATE_TEST_SUITE_P(Layouts, GeneratedPlanAllPairs,
                         ::testing::Values(RouteCase{7, "L", "solid", 30}, RouteCase{1, "double", "double", 20}, RouteCase{3, "T", "solid", 20},
                                           RouteCase{4, "loop", "solid", 20}, RouteCase{6, "L", "double", 20}));

INSTANTIATE_TEST_SUITE_P(Clean, GeneratedPlan,
                         ::testing::Values(Case{1, "double", "solid", false}, Case{2, "L", "double", false},
                                           Case{3, "T", "solid", false}, Case{4, "loop", "double", false}));
INSTANTIATE_TEST_SUITE_P(Snapshot, GeneratedPlan,
                         ::testing::Values(Case{11, "double", "solid", true}, Case{13, "T", "solid", true},
                                           Case{18, "loop", "solid", true}));

}  // namespace
