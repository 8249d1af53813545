#include "sensors/camera_intrinsics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "common/error.h"

namespace sensors {
namespace {

TEST(CameraIntrinsics, FromVerticalFovMatchesPinholeGeometry) {
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(640, 480, 45.0 * std::numbers::pi / 180);
  EXPECT_NEAR(k.fy, 240.0 / std::tan(22.5 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(k.fy, 579.4112549695428, 1e-9);
  EXPECT_EQ(k.fx, k.fy);
  EXPECT_EQ(k.cx, 319.5);
  EXPECT_EQ(k.cy, 239.5);
}

TEST(CameraIntrinsics, UnprojectThenProjectReturnsThePixel) {
  const CameraIntrinsics k{640, 480, 517.3, 516.5, 318.6, 255.3};  // TUM Freiburg 1
  for (double u : {0.0, 13.25, 318.6, 639.0}) {
    for (double v : {0.0, 100.5, 479.0}) {
      for (double z : {0.5, 2.0, 7.25}) {
        const Eigen::Vector3d p = k.Unproject(u, v, z);
        EXPECT_DOUBLE_EQ(p.z(), z);
        const Eigen::Vector2d px = k.Project(p);
        EXPECT_NEAR(px.x(), u, 1e-9);
        EXPECT_NEAR(px.y(), v, 1e-9);
      }
    }
  }
}

TEST(CameraIntrinsics, PrincipalPointLiesOnTheOpticalAxis) {
  const CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(320, 240, 1.0);
  const Eigen::Vector3d p = k.Unproject(k.cx, k.cy, 3.0);
  EXPECT_DOUBLE_EQ(p.x(), 0.0);
  EXPECT_DOUBLE_EQ(p.y(), 0.0);
}

TEST(CameraIntrinsics, ValidateNamesTheField) {
  CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  k.Validate();
  k.width = 0;
  try {
    k.Validate("camera");
    FAIL() << "expected InputError";
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "camera.width = 0: must be in [1, 16384]");
  }
  k.width = 640;
  k.fx = -1;
  EXPECT_THROW(k.Validate(), wf::InputError);
  EXPECT_THROW(CameraIntrinsics::FromVerticalFov(640, 480, 0.0), wf::InputError);
}

// The reader TUM's intrinsics.txt and fakenect's wayfinder_camera.txt share.
TEST(CameraIntrinsics, ReadIntrinsicsLineTakesTheFirstLineThatIsNotACommentAndNamesSourceLine) {
  std::istringstream in("# width height fx fy cx cy\r\n  \r\n640 480 517.3 516.5 318.6 255.3\r\nnot read\n");
  EXPECT_EQ(ReadIntrinsicsLine(in, "k.txt"), (CameraIntrinsics{640, 480, 517.3, 516.5, 318.6, 255.3}));
  auto error = [](const std::string& text) {
    std::istringstream in(text);
    try {
      ReadIntrinsicsLine(in, "k.txt");
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("#\n640 480 525 525 319.5\n"), "k.txt:2: expected `width height fx fy cx cy`");
  EXPECT_EQ(error("640 480 525 525 319.5 239.5 7\n"), "k.txt:1: expected `width height fx fy cx cy`");
  EXPECT_EQ(error("640 480 525 -1 319.5 239.5\n"), "k.txt:1: intrinsics.fy = -1: must be a finite value > 0");
  EXPECT_EQ(error("# only a comment\n\n"), "k.txt: no `width height fx fy cx cy` line");
}

}  // namespace
}  // namespace sensors
