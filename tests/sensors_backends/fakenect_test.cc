// fakenect dumps read directly: the shared recording (and its little-endian trap), the writer, bad input.
#include "sensors/fakenect.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/error.h"
#include "tests/support/test_support.h"

namespace sensors {
namespace {

TEST(KinectRaw, ConversionAndInverse) {
  EXPECT_EQ(KinectRawToMetres(2047), 0.0f);
  EXPECT_NEAR(KinectRawToMetres(702), 0.849, 0.005);  // the data README's median ~0.85 m
  // The fits differ by up to 6 % over 0.4-4 m (each fitted to one device); the tan fit reads farther
  // below ~3.5 m.
  for (int raw = 300; raw <= 950; raw += 50) {
    const double tan_fit = 0.1236 * std::tan(raw / 2842.5 + 1.1863);
    EXPECT_GT(tan_fit, KinectRawToMetres(raw)) << raw;
    EXPECT_NEAR(KinectRawToMetres(raw), tan_fit, 0.07 * tan_fit) << raw;
  }
  for (int raw = 0; raw < 1084; raw += 7) {
    EXPECT_EQ(MetresToKinectRaw(KinectRawToMetres(raw)), raw);
  }
  EXPECT_EQ(MetresToKinectRaw(0.0f), 2047);
}

TEST(FakenectDump, SharedRecordingDecodesLittleEndianDisparity) {
  WF_REQUIRE_SHARED_DATA("kinect1_fakenect/session");
  const auto dir = wftest::SharedDataDir() / "kinect1_fakenect/session";
  const auto index = ReadFakenectIndex(dir);
  EXPECT_EQ(index.size(), 82u);
  cv::Mat raw;
  const cv::Mat depth = ReadFakenectDepth(dir / index[1].file, &raw);
  ASSERT_EQ(index[1].type, 'd');
  double lo, hi;
  cv::minMaxLoc(raw, &lo, &hi);
  EXPECT_EQ(hi, 2047);  // a big-endian reader would see values up to 65535
  EXPECT_GE(lo, 300);
  EXPECT_NEAR(cv::countNonZero(raw == 2047), 108000, 3000);
  std::vector<float> valid;
  for (auto it = depth.begin<float>(); it != depth.end<float>(); ++it) {
    if (*it > 0) valid.push_back(*it);
  }
  std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
  EXPECT_NEAR(valid[valid.size() / 2], 0.85, 0.05);

  FakenectDumpSource s(dir);
  EXPECT_EQ(s.frame_count(), 20u);
  Timestamp last{0};
  long n = 0;
  while (auto f = s.Next()) {
    EXPECT_GT(f->timestamp, last);
    last = f->timestamp;
    ++n;
  }
  EXPECT_EQ(n, 20);
}

RgbdFrame Synthetic(int i) {
  RgbdFrame f;
  f.timestamp = std::chrono::milliseconds(1000 + 33 * i);
  f.intrinsics = CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(10 * i, 20, 30));
  f.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0f + 0.1f * i));
  f.depth_m(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0.0f));
  return f;
}

TEST(FakenectWriter, WritesADumpThatReadsBack) {
  const auto dir = wftest::FreshTempDir("fakenect_writer");
  FakenectWriter w(dir);
  for (int i = 0; i < 4; ++i) w.Write(Synthetic(i));
  w.Finish();
  FakenectDumpSource s(dir);
  ASSERT_EQ(s.frame_count(), 4u);
  EXPECT_EQ(s.intrinsics(), Synthetic(0).intrinsics);  // wayfinder_camera.txt: no re-registration
  for (int i = 0; i < 4; ++i) {
    auto f = s.Next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->timestamp, Synthetic(i).timestamp);
    EXPECT_EQ(cv::norm(f->rgb, Synthetic(i).rgb, cv::NORM_INF), 0.0);
    const float z = 1.0f + 0.1f * i;
    EXPECT_NEAR(f->depth_m.at<float>(100, 100), z, 0.0031 * z * z);  // one raw code
    EXPECT_EQ(f->depth_m.at<float>(5, 5), 0.0f);
  }
  EXPECT_FALSE(s.Next());
}

// Writes the dump that the libfreenect replay test (ctest freenect_replay_synthetic) plays.
TEST(FakenectWriter, WritesReplayFixture) {
  const char* out = std::getenv("WAYFINDER_SYNTHETIC_DUMP");
  if (!out) GTEST_SKIP() << "WAYFINDER_SYNTHETIC_DUMP not set: run by ctest as a fixture";
  std::filesystem::remove_all(out);
  FakenectWriter w(out);
  for (int i = 0; i < 12; ++i) {
    RgbdFrame f = Synthetic(i);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).matrix();  // level, z fwd
    f.T_world_camera = T;
    w.Write(f);
  }
  w.Finish();
}

class FakenectBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = wftest::FreshTempDir("fakenect_bad");
    FakenectWriter w(dir_);
    for (int i = 0; i < 3; ++i) w.Write(Synthetic(i));
    w.Finish();
    index_ = ReadFakenectIndex(dir_);
  }
  void ExpectError(const std::vector<std::string>& parts) {
    try {
      FakenectDumpSource s(dir_);
      while (s.Next()) {
      }
      FAIL() << "no error";
    } catch (const wf::InputError& e) {
      for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  std::filesystem::path dir_;
  std::vector<FakenectIndexEntry> index_;
};

TEST_F(FakenectBadInput, MissingFrameFile) {
  std::filesystem::remove(dir_ / index_[4].file);
  ExpectError({"INDEX.txt:5", index_[4].file, "not found"});
}

TEST_F(FakenectBadInput, DepthPgmOfTheWrongSize) {
  std::ofstream(dir_ / index_[4].file, std::ios::binary) << "P5 320 240 65535\n"
                                                         << std::string(320 * 240 * 2, '\0');
  ExpectError({"INDEX.txt:5", "320x240", "expected 640x480"});
}

TEST_F(FakenectBadInput, TruncatedDepth) {
  std::filesystem::resize_file(dir_ / index_[1].file, 1000);
  ExpectError({"INDEX.txt:2", "truncated"});
}

TEST_F(FakenectBadInput, MalformedIndexLineAndTimeGoingBackwards) {
  std::ofstream(dir_ / "INDEX.txt", std::ios::app) << "x-garbage\n";
  ExpectError({"INDEX.txt:10", "is not"});
  std::ofstream(dir_ / "INDEX.txt") << index_[3].file << "\n" << index_[0].file << "\n";
  ExpectError({"INDEX.txt:2", "backwards"});
}

// Found by fuzz/fakenect_index: an invalid value in wayfinder_camera.txt was reported as
// "wayfinder_camera.txt.fx = 0", with no line and the file name run into the field's; a line with
// more than six values was taken as if the rest were not there.
TEST_F(FakenectBadInput, CameraFileErrorsNameTheFileLineAndField) {
  const std::string path = (dir_ / "wayfinder_camera.txt").string();
  std::ofstream(path) << "# written by wayfinder: depth registered to RGB\n640 480 0 525 319.5 239.5\n";
  ExpectError({path + ":2: intrinsics.fx = 0: must be a finite value > 0"});
  std::ofstream(path) << "640 480 525 525 319.5 239.5 7\n";
  ExpectError({path + ":1: expected `width height fx fy cx cy`"});
  std::istringstream in("\n# c\n640 480 525 525 319.5\n");
  try {
    ReadFakenectCamera(in, "cam.txt");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cam.txt:3: expected `width height fx fy cx cy`");
  }
}

// Found by fuzz/tum and fuzz/fakenect_index: a unix time of 11 whole digits overflowed int64
// nanoseconds (undefined behaviour) instead of being bad input.
// Line ends of any kind (CR LF, a stray second CR, trailing blanks) are not part of the file name,
// and a name with a control character or a space in it is no dump's: the index written back line
// by line reads the same (found by fuzz.fakenect_index: "d-...-1.\r\r\n" kept a CR in the name).
TEST(FakenectIndex, LineEndsAreNotPartOfTheNameAndControlCharactersAreBadInput) {
  std::istringstream in("r-1700000000.5-1.ppm\r\nd-1700000030.4-1.pgm\r\r\na-1700000031.0-2.dump \t\n");
  const std::vector<FakenectIndexEntry> index = ReadFakenectIndex(in, "INDEX.txt");
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[0].file, "r-1700000000.5-1.ppm");
  EXPECT_EQ(index[1].file, "d-1700000030.4-1.pgm");
  EXPECT_EQ(index[2].file, "a-1700000031.0-2.dump");
  std::istringstream bad("r-1700000000.5-1.ppm\nd-1700000030.4-1\r.pgm\n");
  try {
    ReadFakenectIndex(bad, "INDEX.txt");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "INDEX.txt:2: the file name has a space or control character (expected "
              "`<r|d|a>-<unix time>-<ticks>.<ext>`)");
  }
}

TEST(FakenectIndex, UnixTimeBeyondInt64NanosecondsIsBadInput) {
  std::istringstream in("r-1700000000.000000-0.ppm\nd-99999999999.000000-0.pgm\n");
  try {
    ReadFakenectIndex(in, "INDEX.txt");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "INDEX.txt:2: timestamp \"99999999999.000000\" is out of range: at most "
              "9223372036.854775807 s");
  }
}

}  // namespace
}  // namespace sensors
