// Logs from other datasets: millimetre depth and own intrinsics, declared beside the log or by flags.
#include <gtest/gtest.h>

#include <fstream>

#include "common/error.h"
#include "scenarios/sensor_sources.h"
#include "sensors/depth_io.h"
#include "sensors/tum_log.h"
#include "tests/support/test_support.h"

namespace {

// A two-frame TUM-format log whose depth PNGs are in millimetres (1.234 m reads 1234), 320x240.
std::filesystem::path MillimetreLog(const std::string& name, bool scale_file, bool intrinsics_file) {
  const auto dir = wftest::FreshTempDir(name);
  std::filesystem::create_directories(dir / "rgb");
  std::filesystem::create_directories(dir / "depth");
  std::ofstream rgb(dir / "rgb.txt"), depth(dir / "depth.txt");
  for (int i = 0; i < 2; ++i) {
    const std::string stamp = "1600000000." + std::to_string(100000 + i * 33333);
    cv::Mat image(240, 320, CV_8UC3, cv::Scalar(40 * i, 90, 200));
    cv::Mat z(240, 320, CV_32FC1, cv::Scalar(1.234f));
    z.at<float>(10, 10) = 0;  // no reading
    sensors::WriteRgbPng(dir / "rgb" / (stamp + ".png"), image);
    sensors::WriteDepthPng(dir / "depth" / (stamp + ".png"), z, sensors::DepthScale::kMillimetres);
    rgb << stamp << " rgb/" << stamp << ".png\n";
    depth << stamp << " depth/" << stamp << ".png\n";
  }
  if (scale_file) std::ofstream(dir / "depth_scale.txt") << "# depth units per metre\n1000\n";
  if (intrinsics_file) std::ofstream(dir / "intrinsics.txt") << "320 240 270.5 271 160.5 119.5\n";
  return dir;
}

TEST(MillimetreLog, ItsDepthScaleAndIntrinsicsFilesGiveTheRightDepths) {
  const auto dir = MillimetreLog("mm_log", true, true);
  sensors::TumSource source(dir);
  EXPECT_TRUE(source.depth_scale_declared());
  EXPECT_EQ(source.depth_units_per_m(), 1000.0);
  const auto f = source.Next();
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->depth_m.at<float>(100, 100), 1.234f, 1e-6);
  EXPECT_EQ(f->depth_m.at<float>(10, 10), 0.0f);
  EXPECT_EQ(f->intrinsics.fx, 270.5);
  EXPECT_EQ(f->intrinsics.cy, 119.5);
}

TEST(MillimetreLog, WithoutADeclaredScaleItReadsFiveTimesTooNearAndSaysSo) {
  const auto dir = MillimetreLog("mm_log_bare", false, true);
  sensors::TumSource source(dir);
  EXPECT_FALSE(source.depth_scale_declared());
  EXPECT_NEAR(source.Next()->depth_m.at<float>(100, 100), 1.234f / 5, 1e-6);
  // The command line warns on stderr (0.247 m median) and goes on.
  const auto r = wftest::RunWayfinder({"sensors", "info", "tum:" + dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("median depth of the first frame is 0.247 m, implausible"), std::string::npos)
      << r.err;
  // The flag fixes it, and silences the warning.
  const auto fixed = wftest::RunWayfinder({"sensors", "info", "tum:" + dir.string(), "--depth-scale", "1000"});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(fixed.err.find("implausible"), std::string::npos) << fixed.err;
  EXPECT_NE(fixed.out.find("depth       1.234 .. 1.234 m"), std::string::npos) << fixed.out;
}

TEST(MillimetreLog, FlagsBeatTheFiles) {
  const auto dir = MillimetreLog("mm_log_flags", true, true);
  scenarios::SourceSpecOptions so;
  so.depth_units_per_m = 500;  // as if it were half-millimetres
  so.intrinsics = scenarios::ParseIntrinsicsFlag("300,301,150.5,110");
  auto source = scenarios::OpenSource("tum:" + dir.string(), so);
  const auto f = source->Next();
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->depth_m.at<float>(100, 100), 2.468f, 1e-5);
  EXPECT_EQ(f->intrinsics.width, 320);  // the size is the log's own
  EXPECT_EQ(f->intrinsics.fx, 300.0);
  EXPECT_EQ(f->intrinsics.cy, 110.0);
  // The same through the command line: wayfinder sensors info prints the intrinsics it used.
  const auto r = wftest::RunWayfinder(
      {"sensors", "info", "tum:" + dir.string(), "--intrinsics", "300,301,150.5,110"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("320x240 fx 300.000 fy 301.000 cx 150.500 cy 110.000"), std::string::npos)
      << r.out;
}

TEST(MillimetreLog, BadFlagsAndFilesAreOneLineErrors) {
  EXPECT_THROW(scenarios::ParseIntrinsicsFlag("300,301,150"), wf::InputError);
  EXPECT_THROW(scenarios::ParseIntrinsicsFlag("300,-1,150,2"), wf::InputError);
  EXPECT_THROW(scenarios::ParseIntrinsicsFlag("300,301,150,x"), wf::InputError);
  EXPECT_THROW(scenarios::CheckDepthScaleFlag(0), wf::InputError);
  const auto dir = MillimetreLog("mm_log_bad", false, false);
  std::ofstream(dir / "depth_scale.txt") << "millimetres\n";
  try {
    sensors::TumSource source(dir);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_scale.txt:1: expected one number"), std::string::npos)
        << e.what();
  }
  const auto r = wftest::RunWayfinder({"vo", "--source", "tum:" + dir.string(), "--out",
                                       (dir / "est.txt").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("wayfinder: "), std::string::npos) << r.err;
  const auto s = wftest::RunWayfinder({"vo", "--source", "sim:x.xml:cam", "--frames", "3",
                                       "--depth-scale", "1000", "--out", (dir / "est.txt").string()});
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("--depth-scale: applies to TUM logs"), std::string::npos) << s.err;
}

}  // namespace
