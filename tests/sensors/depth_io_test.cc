#include "sensors/depth_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <span>
#include <vector>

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


// Found by fuzz/depth_png: a PNG header claiming 100000 x 100000 pixels made cv::imdecode throw
// cv::Exception (OpenCV's own 2^30-pixel limit) instead of wf::InputError, and one claiming 30000 x
// 30000 (under that limit) made it allocate 1.8 GB before finding the data missing. Both are 83-byte
// files: signature, IHDR (16-bit grey), one IDAT of 4 KiB of zeros, IEND.
const unsigned char kPng100000[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x01, 0x86, 0xa0, 0x00, 0x01, 0x86, 0xa0, 0x10, 0x00, 0x00, 0x00, 0x00, 0xdd, 0xa9, 0x88,
    0x57, 0x00, 0x00, 0x00, 0x1a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0xed, 0xc1, 0x01, 0x0d, 0x00,
    0x00, 0x00, 0xc2, 0xa0, 0xf7, 0x4f, 0x6d, 0x0f, 0x07, 0x14, 0x00, 0x00, 0x00, 0xf0, 0x6e, 0x10,
    0x00, 0x00, 0x01, 0x4b, 0x9e, 0xa3, 0x3c, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae,
    0x42, 0x60, 0x82};
const unsigned char kPng30000[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x00, 0x75, 0x30, 0x00, 0x00, 0x75, 0x30, 0x10, 0x00, 0x00, 0x00, 0x00, 0x13, 0xdc, 0x7b,
    0x25, 0x00, 0x00, 0x00, 0x1a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0xed, 0xc1, 0x01, 0x0d, 0x00,
    0x00, 0x00, 0xc2, 0xa0, 0xf7, 0x4f, 0x6d, 0x0f, 0x07, 0x14, 0x00, 0x00, 0x00, 0xf0, 0x6e, 0x10,
    0x00, 0x00, 0x01, 0x4b, 0x9e, 0xa3, 0x3c, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae,
    0x42, 0x60, 0x82};

std::string DecodeError(std::span<const unsigned char> bytes, const std::string& source) {
  try {
    DecodeDepthPng(bytes, DepthScale::kTum, source);
  } catch (const wf::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no error";
}

TEST(DepthIo, HugeClaimedSizeIsRefusedFromTheHeaderNamingTheFile) {
  const auto dir = wftest::FreshTempDir("huge");
  std::ofstream(dir / "huge.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(kPng100000), sizeof kPng100000);
  try {
    ReadDepthPng(dir / "huge.png", DepthScale::kTum);
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "huge.png").string() +
                                         ": PNG header says 100000x100000 pixels: a depth image may "
                                         "have 1 to 8192 pixels a side");
  }
  EXPECT_EQ(DecodeError(kPng30000, "d.png"),
            "d.png: PNG header says 30000x30000 pixels: a depth image may have 1 to 8192 pixels a side");
}

TEST(DepthIo, OnlySixteenBitGreyPngIsDepth) {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)), png);
  EXPECT_EQ(DecodeError(png, "d.png"),
            "d.png: PNG is 8-bit RGB: a depth image must be 16-bit greyscale");
  cv::imencode(".png", cv::Mat(4, 4, CV_16UC4, cv::Scalar::all(9)), png);
  EXPECT_EQ(DecodeError(png, "d.png"),
            "d.png: PNG is 16-bit RGB with alpha: a depth image must be 16-bit greyscale");
  cv::imencode(".tiff", cv::Mat(4, 4, CV_16UC1, cv::Scalar(9)), png);
  EXPECT_EQ(DecodeError(png, "d.tiff"), "d.tiff: not a PNG image");
  EXPECT_EQ(DecodeError({}, "e.png"), "e.png: not a PNG image");
  // The header alone, without image data.
  EXPECT_EQ(DecodeError(std::span<const unsigned char>(kPng30000, 33), "t.png").rfind("t.png: ", 0), 0u);
  cv::imencode(".png", cv::Mat(3, 2, CV_16UC1, cv::Scalar(5000)), png);
  const cv::Mat d = DecodeDepthPng(png, DepthScale::kTum, "ok.png");
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_EQ(d.size(), cv::Size(2, 3));
  EXPECT_FLOAT_EQ(d.at<float>(2, 1), 1.0f);
}

// The colour reader had the same faults as the depth reader (cv::Exception for 100000 x 100000, 1.8 GB
// for 30000 x 30000): a PNG's header is checked the same way; TUM logs read their RGB with it.
TEST(DepthIo, ColourReaderRefusesHugeClaimedSizeNamingTheFile) {
  const auto dir = wftest::FreshTempDir("huge_rgb");
  std::ofstream(dir / "huge.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(kPng100000), sizeof kPng100000);
  try {
    ReadRgbImage(dir / "huge.png");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "huge.png").string() +
                                         ": PNG header says 100000x100000 pixels: an image may have "
                                         "1 to 8192 pixels a side");
  }
  try {
    DecodeRgbImage(kPng30000, "c.png");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "c.png: PNG header says 30000x30000 pixels: an image may have 1 to 8192 pixels a side");
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(2, 3, CV_8UC3, cv::Scalar(1, 2, 3)), png);  // B, G, R
  const cv::Mat rgb = DecodeRgbImage(png, "ok.png");
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(3, 2, 1));
}

}  // namespace
}  // namespace sensors
