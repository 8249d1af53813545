#include "sensors/depth_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "tests/support/test_support.h"

namespace sensors {
namespace {

cv::Mat Ramp(int rows, int cols, double step_m) {
  cv::Mat d(rows, cols, CV_32FC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) d.at<float>(r, c) = static_cast<float>((r * cols + c) * step_m);
  }
  return d;
}

TEST(DepthIo, MillimetrePngRoundTripIsExactToTheMillimetre) {
  const auto dir = wftest::FreshTempDir("mm");
  const cv::Mat depth = Ramp(48, 64, 0.0037);  // 0 .. 11.4 m in odd steps
  WriteDepthPng(dir / "d.png", depth, DepthScale::kMillimetres);
  const cv::Mat back = ReadDepthPng(dir / "d.png", DepthScale::kMillimetres);
  ASSERT_EQ(back.type(), CV_32FC1);
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      EXPECT_NEAR(back.at<float>(r, c), depth.at<float>(r, c), 0.0005 + 1e-6);
    }
  }
  // Units written are exactly round(depth * 1000).
  const cv::Mat units = cv::imread((dir / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(units.type(), CV_16UC1);
  EXPECT_EQ(units.at<uint16_t>(0, 1), 4);   // 3.7 mm
  EXPECT_EQ(units.at<uint16_t>(1, 0), 237);  // 64 * 3.7 mm = 236.8 mm
  // Integer millimetres survive a second round trip bit for bit.
  WriteDepthPng(dir / "d2.png", back, DepthScale::kMillimetres);
  const cv::Mat units2 = cv::imread((dir / "d2.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(units != units2), 0);
}

TEST(DepthIo, TumScaleIsFiveThousandUnitsPerMetre) {
  const auto dir = wftest::FreshTempDir("tum");
  cv::Mat depth(2, 3, CV_32FC1);
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(0, 1) = 1.0f;
  depth.at<float>(0, 2) = 0.0002f;
  depth.at<float>(1, 0) = 13.107f;  // 65535 / 5000
  depth.at<float>(1, 1) = 20.0f;    // out of the format's range: no reading, not a clamped one
  depth.at<float>(1, 2) = 2.5f;
  WriteDepthPng(dir / "d.png", depth, DepthScale::kTum);
  const cv::Mat units = cv::imread((dir / "d.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(units.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(units.at<uint16_t>(0, 1), 5000);
  EXPECT_EQ(units.at<uint16_t>(0, 2), 1);
  EXPECT_EQ(units.at<uint16_t>(1, 0), 65535);
  EXPECT_EQ(units.at<uint16_t>(1, 1), 0);
  EXPECT_EQ(units.at<uint16_t>(1, 2), 12500);
  const cv::Mat back = ReadDepthPng(dir / "d.png", DepthScale::kTum);
  EXPECT_FLOAT_EQ(back.at<float>(0, 1), 1.0f);
  EXPECT_FLOAT_EQ(back.at<float>(1, 2), 2.5f);
  EXPECT_FLOAT_EQ(back.at<float>(0, 2), 0.0002f);
}

TEST(DepthIo, ReadingBadFilesNamesThem) {
  const auto dir = wftest::FreshTempDir("bad");
  try {
    ReadDepthPng(dir / "missing.png", DepthScale::kTum);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png: depth image not found"), std::string::npos);
  }
  cv::imwrite((dir / "rgb.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(ReadDepthPng(dir / "rgb.png", DepthScale::kTum), wf::InputError);
  std::ofstream(dir / "junk.png") << "not a png";
  EXPECT_THROW(ReadDepthPng(dir / "junk.png", DepthScale::kTum), wf::InputError);
}

TEST(DepthIo, PreviewIsBlackWhereThereIsNoReading) {
  cv::Mat depth(2, 2, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(1, 1) = 4.0f;
  const cv::Mat p = DepthPreview(depth);
  EXPECT_EQ(p.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_NE(p.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  // Near is red-ish (BGR: red channel dominates), far is blue-ish.
  EXPECT_GT(p.at<cv::Vec3b>(0, 1)[2], p.at<cv::Vec3b>(0, 1)[0]);
  EXPECT_GT(p.at<cv::Vec3b>(1, 1)[0], p.at<cv::Vec3b>(1, 1)[2]);
}

}  // namespace
}  // namespace sensors
