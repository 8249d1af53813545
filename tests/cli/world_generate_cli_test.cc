// `wayfinder world generate`: the same seed gives byte-identical plan, truth and world.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/test_support.h"

namespace {

TEST(WorldGenerateCli, SameSeedGivesByteIdenticalOutputs) {
  const auto a = wftest::FreshTempDir("a");
  const auto b = wftest::FreshTempDir("b");
  for (const auto& dir : {a, b}) {
    const auto r = wftest::RunWayfinder(
        {"world", "generate", "--seed", "11", "--layout", "T", "--rooms", "24", "--out", dir.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("24 rooms"), std::string::npos) << r.out;
  }
  for (const char* f : {"plan.png", "plan_truth.json", "world/world.xml", "world/occupancy.png",
                        "world/occupancy.json", "world/floor.png"}) {
    const std::string first = wftest::ReadFile(a / f);
    ASSERT_FALSE(first.empty()) << f;
    EXPECT_EQ(first, wftest::ReadFile(b / f)) << f << " differs between two runs with the same seed";
  }
  const auto c = wftest::FreshTempDir("c");
  ASSERT_EQ(wftest::RunWayfinder({"world", "generate", "--seed", "12", "--layout", "T", "--rooms", "24",
                                  "--out", c.string()})
                .exit_code,
            0);
  EXPECT_NE(wftest::ReadFile(a / "plan.png"), wftest::ReadFile(c / "plan.png"));
}

TEST(WorldGenerateCli, SnapshotModeKeepsTheCleanPlanBesideIt) {
  const auto dir = wftest::FreshTempDir("snap");
  const auto r = wftest::RunWayfinder({"world", "generate", "--seed", "3", "--snapshot", "--out", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "plan_clean.png"));
  const std::string truth = wftest::ReadFile(dir / "plan_truth.json");
  EXPECT_NE(truth.find("\"H_snapshot_plan\": ["), std::string::npos);
  EXPECT_EQ(truth.find("\"H_snapshot_plan\": null"), std::string::npos);
}

TEST(WorldGenerateCli, BadOptionsAreOneLineErrors) {
  const auto dir = wftest::FreshTempDir("bad");
  const auto r = wftest::RunWayfinder({"world", "generate", "--seed", "1", "--rooms", "5", "--out", dir.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "wayfinder: plan.rooms = 5: must be in [10, 60]\n");
  const auto r2 = wftest::RunWayfinder({"world", "generate", "--seed", "1", "--layout", "Z", "--out", dir.string()});
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("plan.layout"), std::string::npos) << r2.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "plan.png"));
}

}  // namespace
