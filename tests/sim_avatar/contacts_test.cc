#include "sim/contacts.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace sim {
namespace {

using std::chrono::milliseconds;

Touch At(const char* geom, int start_ms, int end_ms, double depth_m = 0.001, double speed_mps = 0.2) {
  Touch t;
  t.start = milliseconds(start_ms);
  t.end = milliseconds(end_ms);
  t.geom = geom;
  t.depth_m = depth_m;
  t.speed_mps = speed_mps;
  return t;
}

TEST(Contacts, KindsFollowTheWorldWritersGeomNames) {
  EXPECT_EQ(ContactKindOf("wall"), ContactKind::kScrape);
  EXPECT_EQ(ContactKindOf("wall_12"), ContactKind::kScrape);
  EXPECT_EQ(ContactKindOf("obstacle_0"), ContactKind::kObstacle);
  EXPECT_EQ(ContactKindOf("furniture_3"), ContactKind::kObstacle);
  EXPECT_EQ(ContactKindOf("step_1"), ContactKind::kObstacle);
  EXPECT_EQ(ContactKindOf("walls"), ContactKind::kObstacle) << "a prefix, not any name that starts alike";
  EXPECT_STREQ(ContactKindName(ContactKind::kScrape), "scrape");
  EXPECT_STREQ(ContactKindName(ContactKind::kObstacle), "obstacle");
}

TEST(Contacts, ChatterWithinHalfASecondIsOneEventAndAFreeHalfSecondStartsAnother) {
  // A wall hit 4 times within 14 ms (the chatter), then again 0.49 s after the last touch
  // ended, then after 0.5 s free.
  const std::vector<Touch> touches = {At("wall_3", 1000, 1002, 0.002, 1.1), At("wall_3", 1006, 1008),
                                      At("wall_3", 1010, 1012), At("wall_3", 1014, 1016, 0.004, 0.3),
                                      At("wall_3", 1506, 1600), At("wall_3", 2100, 2200)};
  const std::vector<ContactEvent> e = MergeContacts(touches);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].touches, 5);
  EXPECT_EQ(e[0].start, milliseconds(1000));
  EXPECT_EQ(e[0].end, milliseconds(1600));
  EXPECT_DOUBLE_EQ(e[0].depth_m, 0.004);
  EXPECT_DOUBLE_EQ(e[0].speed_mps, 1.1);
  EXPECT_EQ(e[1].touches, 1);
  EXPECT_EQ(e[1].start, milliseconds(2100));
  EXPECT_EQ(MergeContacts(touches, milliseconds(0)).size(), 6u) << "no merging without a free time";
}

TEST(Contacts, SlidingAlongWallBoxesIsOneScrapeButAnObstacleHitDuringItIsCountedApart) {
  // A shoulder slides from one wall box to the next (overlapping touches) and, meanwhile, hits a box.
  const std::vector<Touch> touches = {At("wall_1", 0, 800), At("obstacle_0", 500, 700, 0.01, 0.9),
                                      At("wall_2", 790, 1500)};
  const std::vector<ContactEvent> e = MergeContacts(touches);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].kind, ContactKind::kScrape);
  EXPECT_EQ(e[0].geom, "wall_1");
  EXPECT_EQ(e[0].end, milliseconds(1500));
  EXPECT_EQ(e[0].touches, 2);
  EXPECT_EQ(e[1].kind, ContactKind::kObstacle);
  EXPECT_EQ(e[1].geom, "obstacle_0");
  EXPECT_DOUBLE_EQ(e[1].speed_mps, 0.9);
}

TEST(Contacts, UnsortedTouchesGiveTheSameEventsAndTiesPutTheObstacleFirst) {
  const std::vector<Touch> sorted = {At("wall", 0, 10), At("obstacle_1", 0, 10), At("obstacle_1", 2000, 2010)};
  const std::vector<Touch> shuffled = {sorted[2], sorted[0], sorted[1]};
  const std::vector<ContactEvent> a = MergeContacts(sorted), b = MergeContacts(shuffled);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(a[0].kind, ContactKind::kObstacle);
  EXPECT_EQ(a[1].kind, ContactKind::kScrape);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].geom, b[i].geom);
    EXPECT_EQ(a[i].start, b[i].start);
  }
  EXPECT_THROW(MergeContacts(sorted, milliseconds(-1)), std::invalid_argument);
  EXPECT_TRUE(MergeContacts({}).empty());
}

}  // namespace
}  // namespace sim
