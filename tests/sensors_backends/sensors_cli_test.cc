// `wayfinder sensors record | info | compare` end to end on small logs.
#include <gtest/gtest.h>

#include "sensors/tum_log.h"
#include "tests/support/test_support.h"

namespace {

TEST(SensorsCli, RecordsTumAsFakenectAndBackAndReportsInfo) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const auto dir = wftest::FreshTempDir("sensors_cli");
  const std::string tum = (wftest::SharedDataDir() / "tum_fr1_xyz").string();
  auto r = wftest::RunWayfinder({"sensors", "record", "--source", "tum:" + tum, "--format",
                                 "fakenect", "--frames", "5", "--out", (dir / "dump").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 5 frames"), std::string::npos) << r.out;
  r = wftest::RunWayfinder({"sensors", "record", "--source", "fakenect:" + (dir / "dump").string(),
                            "--out", (dir / "tum").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  sensors::TumSource back(dir / "tum");
  EXPECT_EQ(back.frame_count(), 5u);
  r = wftest::RunWayfinder({"sensors", "info", (dir / "tum").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("640x480 fx 525.000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames      5 read"), std::string::npos) << r.out;
  r = wftest::RunWayfinder({"sensors", "compare", "--real", tum, "--sim", (dir / "tum").string(),
                            "--frames", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("depth step at 2 m"), std::string::npos) << r.out;
}

TEST(SensorsCli, BadSourceSpecIsExitTwo) {
  const auto r = wftest::RunWayfinder({"sensors", "info", "nonsense:thing"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected sim:WORLD.xml:CAMERA"), std::string::npos) << r.err;
  const auto missing = wftest::RunWayfinder({"sensors", "info", "tum:/nonexistent/log"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/log"), std::string::npos) << missing.err;
}

}  // namespace
