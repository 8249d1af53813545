// The parser on generated plans with exact truth (worlds::GeneratePlan): every room found and read,
// every door associated with its room, and a long route that passes the same doors as the truth's.
// Small plans (10 rooms) keep the test short; the full figures come from `wayfinder plan eval`.
#include <gtest/gtest.h>

#include <algorithm>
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

INSTANTIATE_TEST_SUITE_P(Clean, GeneratedPlan,
                         ::testing::Values(Case{1, "double", "solid", false}, Case{2, "L", "double", false},
                                           Case{3, "T", "solid", false}, Case{4, "loop", "double", false}));
INSTANTIATE_TEST_SUITE_P(Snapshot, GeneratedPlan,
                         ::testing::Values(Case{11, "double", "solid", true}, Case{13, "T", "solid", true},
                                           Case{18, "loop", "solid", true}));

}  // namespace
