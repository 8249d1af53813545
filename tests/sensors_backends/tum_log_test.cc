// TUM RGB-D logs: association, exact round trips, the shared fr1/xyz log, bad input.
#include "sensors/tum_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/error.h"
#include "sensors/depth_io.h"
#include "tests/support/test_support.h"

namespace sensors {
namespace {

Timestamp Ms(int64_t ms) { return std::chrono::milliseconds(ms); }

std::vector<RgbdFrame> SyntheticFrames(int n, bool posed) {
  std::vector<RgbdFrame> frames;
  CameraIntrinsics k = CameraIntrinsics::FromVerticalFov(64, 48, 0.9);
  cv::RNG rng(4);
  for (int i = 0; i < n; ++i) {
    RgbdFrame f;
    f.timestamp = Timestamp(1'700'000'000'000'000'000LL + i * 33'333'000LL);
    f.intrinsics = k;
    f.rgb = cv::Mat(48, 64, CV_8UC3);
    rng.fill(f.rgb, cv::RNG::UNIFORM, 0, 256);
    cv::Mat units(48, 64, CV_16UC1);
    rng.fill(units, cv::RNG::UNIFORM, 0, 40000);
    units.at<uint16_t>(3, 4) = 0;  // no reading
    f.depth_m = UnitsToDepth(units, DepthScale::kTum);
    if (posed) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.2, 1, 0.3).normalized()).matrix();
      T.translation() = Eigen::Vector3d(0.1 * i, -0.2, 1.5 + 0.01 * i);
      f.T_world_camera = T;
    }
    frames.push_back(f);
  }
  return frames;
}

void WriteAll(const std::filesystem::path& dir, const std::vector<RgbdFrame>& frames) {
  TumWriter w(dir);
  for (const auto& f : frames) w.Write(f);
  w.Finish();
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(TumAssociation, GreedyBestMatchesWithinTheWindowLikeAssociatePy) {
  // rgb 0, 33, 66, 100; depth 10, 30, 95, 200. 0 and 33 both want 30: 33 wins (3 ms), 0 takes 10.
  const auto pairs = AssociateTimestamps({Ms(0), Ms(33), Ms(66), Ms(100)},
                                         {Ms(10), Ms(30), Ms(95), Ms(200)}, Ms(20));
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0], std::make_pair(size_t{0}, size_t{0}));
  EXPECT_EQ(pairs[1], std::make_pair(size_t{1}, size_t{1}));
  EXPECT_EQ(pairs[2], std::make_pair(size_t{3}, size_t{2}));  // 66 has nothing within 20 ms
}

TEST(TumLog, WriteReadRoundTripIsExact) {
  const auto dir = wftest::FreshTempDir("tum_round_trip");
  const auto frames = SyntheticFrames(5, true);
  WriteAll(dir / "a", frames);
  TumSource source(dir / "a");
  ASSERT_EQ(source.frame_count(), 5u);
  for (const RgbdFrame& want : frames) {
    auto got = source.Next();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->timestamp, want.timestamp);
    EXPECT_EQ(got->intrinsics, want.intrinsics);
    EXPECT_EQ(cv::norm(got->rgb, want.rgb, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(DepthToUnits(got->depth_m, DepthScale::kTum),
                       DepthToUnits(want.depth_m, DepthScale::kTum), cv::NORM_INF),
              0.0);
    ASSERT_TRUE(got->T_world_camera);
    EXPECT_TRUE(got->T_world_camera->isApprox(*want.T_world_camera, 1e-12));
  }
  EXPECT_FALSE(source.Next());
  // Reading and writing again reproduces the index files byte for byte (ground truth: equal to
  // 1e-12, since quaternions pass through rotation matrices).
  TumSource again(dir / "a");
  RecordTum(again, dir / "b");
  const auto ga = ReadTumTrajectory(dir / "a" / "groundtruth.txt");
  const auto gb = ReadTumTrajectory(dir / "b" / "groundtruth.txt");
  ASSERT_EQ(ga.size(), gb.size());
  for (size_t i = 0; i < ga.size(); ++i) {
    EXPECT_EQ(ga[i].t, gb[i].t);
    EXPECT_TRUE(ga[i].T_world_camera.isApprox(gb[i].T_world_camera, 1e-12));
  }
  for (const char* f : {"rgb.txt", "depth.txt", "associations.txt", "intrinsics.txt"}) {
    std::ifstream a(dir / "a" / f), b(dir / "b" / f);
    const std::string ta((std::istreambuf_iterator<char>(a)), {}),
        tb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(ta, tb) << f;
  }
}

TEST(TumLog, NoGroundTruthFileWhenFramesHaveNoPose) {
  const auto dir = wftest::FreshTempDir("tum_no_pose");
  WriteAll(dir, SyntheticFrames(2, false));
  EXPECT_FALSE(std::filesystem::exists(dir / "groundtruth.txt"));
  TumSource s(dir);
  auto f = s.Next();
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->T_world_camera);
}

TEST(TumLog, ReadsTheSharedFr1XyzLogWithItsAssociations) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const auto dir = wftest::SharedDataDir() / "tum_fr1_xyz";
  TumSource s(dir);
  // Our association reproduces the shipped associations.txt (made by associate.py).
  std::ifstream in(dir / "associations.txt");
  std::vector<std::string> want;
  for (std::string a, b, c, d; in >> a >> b >> c >> d;) want.push_back(a);
  ASSERT_EQ(s.frame_count(), want.size());
  ASSERT_EQ(want.size(), 32u);
  size_t i = 0;
  while (auto f = s.Next()) {
    EXPECT_EQ(FormatTumTimestamp(f->timestamp), want[i]) << i;
    ASSERT_TRUE(f->T_world_camera) << "ground truth covers frame " << i;
    double lo, hi;
    cv::minMaxLoc(f->depth_m, &lo, &hi);
    EXPECT_GT(hi, 1.0);
    EXPECT_LT(hi, 10.0);
    ++i;
  }
  EXPECT_EQ(i, 32u);
}

class TumBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = wftest::FreshTempDir("tum_bad");
    WriteAll(dir_, SyntheticFrames(3, true));
  }
  // Expects construction or reading to throw InputError whose message contains each of `parts`.
  void ExpectError(const std::vector<std::string>& parts) {
    try {
      TumSource s(dir_);
      long n = 0;
      while (s.Next()) ++n;
      FAIL() << "no error; read " << n << " frames";
    } catch (const wf::InputError& e) {
      for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  std::string FirstRgb() {
    std::ifstream in(dir_ / "rgb.txt");
    std::string line;
    while (std::getline(in, line)) {
      if (line[0] != '#') return line.substr(line.find(' ') + 1);
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(TumBadInput, MissingFrameFile) {
  const std::string f = FirstRgb();
  std::filesystem::remove(dir_ / f);
  ExpectError({"rgb.txt:4", f, "not found"});
}

TEST_F(TumBadInput, TruncatedPng) {
  std::ifstream in(dir_ / "depth.txt");
  std::string line, file;
  while (std::getline(in, line)) {
    if (line[0] != '#') file = line.substr(line.find(' ') + 1);  // the last one
  }
  const auto size = std::filesystem::file_size(dir_ / file);
  std::filesystem::resize_file(dir_ / file, size / 2);
  // The first two frames come out whole, then the error; the broken frame is never handed out.
  TumSource s(dir_);
  EXPECT_TRUE(s.Next());
  EXPECT_TRUE(s.Next());
  try {
    s.Next();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.txt:6"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

TEST_F(TumBadInput, DepthOfTheWrongSize) {
  std::ifstream in(dir_ / "depth.txt");
  std::string line, file;
  while (std::getline(in, line)) {
    if (line[0] != '#' && file.empty()) file = line.substr(line.find(' ') + 1);
  }
  WriteDepthPng(dir_ / file, cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)), DepthScale::kTum);
  ExpectError({"depth.txt:4", "10x10", "expected 64x48"});
}

TEST_F(TumBadInput, MalformedGroundTruthLine) {
  std::ofstream(dir_ / "groundtruth.txt", std::ios::app) << "1800000000.5 1 2 3 0 0\n";
  ExpectError({"groundtruth.txt:6", "expected 8 numbers"});
}

TEST_F(TumBadInput, TimestampsOutOfOrder) {
  WriteText(dir_ / "depth.txt",
            "# depth\n1700000000.100000 depth/a.png\n1700000000.050000 depth/b.png\n");
  ExpectError({"depth.txt:3", "not after the previous"});
}

TEST_F(TumBadInput, MalformedTimestamp) {
  WriteText(dir_ / "rgb.txt", "1700000000.1e3 rgb/a.png\n");
  ExpectError({"rgb.txt:1", "timestamp"});
}

// Found by fuzz/tum: an invalid value in intrinsics.txt was reported as "intrinsics.txt.fx = 0", with
// no line and the file name run into the field's.
// One range for depth units per metre, whoever declares them: depth_scale.txt, TumLogOptions, a flag.
TEST_F(TumBadInput, DepthScaleOutOfRangeNamesTheFileLineOrField) {
  const std::string path = (dir_ / "depth_scale.txt").string();
  WriteText(dir_ / "depth_scale.txt", "# depth units per metre\n1000001\n");
  ExpectError({path + ":2: depth_units_per_m = 1000001: must be in (0, 1e+06] depth units per metre"});
  WriteText(dir_ / "depth_scale.txt", "1000 mm\n");
  ExpectError({path + ":1: expected one number, depth units per metre"});
  WriteText(dir_ / "depth_scale.txt", "1e6\n");
  EXPECT_EQ(TumSource(dir_).depth_units_per_m(), 1e6);
  TumLogOptions o;
  o.depth_units_per_m = 0;
  try {
    o.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "tum.depth_units_per_m = 0: must be in (0, 1e+06] depth units per metre (1000 for millimetres)");
  }
  EXPECT_EQ(CheckDepthUnitsPerM(kMaxDepthUnitsPerM, "--depth-scale"), 1e6);
  EXPECT_THROW(CheckDepthUnitsPerM(-5000, "--depth-scale"), wf::InputError);
}

TEST_F(TumBadInput, InvalidIntrinsicsNameTheFileLineAndField) {
  WriteText(dir_ / "intrinsics.txt", "# width height fx fy cx cy\n640 480 0 525 319.5 239.5\n");
  const std::string path = (dir_ / "intrinsics.txt").string();
  ExpectError({path + ":2: intrinsics.fx = 0: must be a finite value > 0"});
  std::istringstream in("\n\n0 480 525 525 319.5 239.5\n");
  try {
    ReadTumIntrinsics(in, "k.txt");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "k.txt:3: intrinsics.width = 0: must be in [1, 16384]");
  }
}

// Found by fuzz/tum: a stamp of 11 whole digits overflowed int64 nanoseconds (undefined behaviour).
TEST_F(TumBadInput, StampBeyondInt64NanosecondsIsBadInput) {
  WriteText(dir_ / "rgb.txt", "# rgb\n99999999999.999999999 rgb/a.png\n");
  ExpectError({"rgb.txt:2: timestamp \"99999999999.999999999\" is out of range"});
}

}  // namespace
}  // namespace sensors
