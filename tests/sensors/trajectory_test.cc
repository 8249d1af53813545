// TUM timestamps and trajectories from text: exact parsing, and inputs the fuzzer (fuzz/tum) found.
#include "sensors/trajectory.h"

#include <gtest/gtest.h>

#include <functional>
#include <sstream>

#include "common/error.h"

namespace sensors {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const wf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TumTimestamp, ParsesExactlyToTheNanosecond) {
  EXPECT_EQ(ParseTumTimestamp("1305031102.175304", "x").count(), 1305031102175304000LL);
  EXPECT_EQ(ParseTumTimestamp("0.000000001", "x").count(), 1);
  EXPECT_EQ(ParseTumTimestamp("7", "x").count(), 7000000000LL);
  EXPECT_EQ(FormatTumTimestamp(Timestamp(1305031102175304000LL)), "1305031102.175304");
  EXPECT_EQ(FormatTumTimestamp(Timestamp(1)), "0.000000001");
}

// Found by fuzz/tum: 11 integer digits overflowed int64 nanoseconds (UBSan: signed overflow).
TEST(TumTimestamp, StampsBeyondInt64NanosecondsAreBadInput) {
  EXPECT_EQ(ErrorOf([] { ParseTumTimestamp("99999999999.999999999", "rgb.txt:3"); }),
            "rgb.txt:3: timestamp \"99999999999.999999999\" is out of range: at most "
            "9223372036.854775807 s");
  EXPECT_NE(ErrorOf([] { ParseTumTimestamp("9223372036.854775808", "x"); }).find("out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseTumTimestamp("9223372037", "x"); }).find("out of range"),
            std::string::npos);
  // The largest stamp that fits is read exactly.
  EXPECT_EQ(ParseTumTimestamp("9223372036.854775807", "x").count(), INT64_MAX);
}

TEST(TumTrajectory, StreamReaderNamesTheSourceAndLine) {
  std::istringstream in("# header\n1.5 1 2 3 0 0 0 1\n2.5 1 2 3 0 0 0 1 9\n");
  EXPECT_EQ(ErrorOf([&] { ReadTumTrajectory(in, "est.txt"); }),
            "est.txt:3: expected 8 numbers `timestamp tx ty tz qx qy qz qw`, found more");
}

TEST(TumTrajectory, FormattedTextReadsBackBitForBit) {
  Trajectory t(2);
  t[0].t = Timestamp(1305031102175304000LL);
  t[0].T_world_camera.translation() << 0.1, -1e-17, 3.0000000000000004;
  t[1].t = Timestamp(1305031102175304001LL);
  t[1].T_world_camera.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).matrix();
  std::istringstream in(FormatTumTrajectory(t, "test"));
  const Trajectory back = ReadTumTrajectory(in, "mem");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].t, t[0].t);
  EXPECT_EQ(back[1].t, t[1].t);
  EXPECT_EQ(back[0].T_world_camera.translation(), t[0].T_world_camera.translation());
  EXPECT_NEAR((back[1].T_world_camera.linear() - t[1].T_world_camera.linear()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace sensors
