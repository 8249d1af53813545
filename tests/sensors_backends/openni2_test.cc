// The OpenNI2 backend played for real: OniWriter writes .oni files, Debian's OpenNI2 (libOniFile, the
// same driver every OpenNI2 application uses) plays them, OpenNi2Source hands out what OpenNI decoded.
#include "sensors/openni2_source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "common/error.h"
#include "sensors/oni_writer.h"
#include "sensors/tum_log.h"
#include "tests/support/test_support.h"

namespace sensors {
namespace {

// Frames with every kind of depth a writer must handle: a ramp over 0.3-9 m, holes, sub-millimetre
// readings (round to 0), values beyond 16z's 32.767 m, and seeded random colour. Timestamps 33.3 ms
// apart with sub-microsecond parts (rounded by the format).
class PatternSource : public RgbdSource {
 public:
  PatternSource(int n, int width, int height) : n_(n), k_(CameraIntrinsics::FromVerticalFov(width, height, 0.85)) {}
  std::string name() const override { return "pattern"; }
  CameraIntrinsics intrinsics() const override { return k_; }

 private:
  std::optional<RgbdFrame> DoNext() override {
    if (i_ >= n_) return std::nullopt;
    RgbdFrame f;
    f.timestamp = std::chrono::nanoseconds(1'000'000'000LL + 33'333'333LL * i_ + 499 * (i_ % 3));
    f.intrinsics = k_;
    f.rgb.create(k_.height, k_.width, CV_8UC3);
    cv::RNG(1234 + i_).fill(f.rgb, cv::RNG::UNIFORM, 0, 256);
    f.depth_m.create(k_.height, k_.width, CV_32FC1);
    std::uniform_real_distribution<float> jitter(-0.004f, 0.004f);
    for (int v = 0; v < k_.height; ++v) {
      float* row = f.depth_m.ptr<float>(v);
      for (int u = 0; u < k_.width; ++u) {
        float z = 0.3f + 8.7f * u / k_.width + 0.01f * i_ + jitter(rng_);
        if ((u / 7 + v / 5 + i_) % 11 == 0) z = 0.0f;      // holes
        if (u == 3 && v % 2 == 0) z = 0.0004f;              // rounds to no reading
        if (u == 5 && v == 5) z = 40.0f;                    // beyond 16z's range
        row[u] = z;
      }
    }
    ++i_;
    return f;
  }
  int n_, i_ = 0;
  CameraIntrinsics k_;
  std::mt19937 rng_{7};
};

// What a player must return for `written`: millimetres rounded, out-of-range as no reading.
cv::Mat ExpectedDepth(const cv::Mat& written, OniDepthCodec codec) {
  const float max_mm = codec == OniDepthCodec::k16z ? 32767.0f : 65535.0f;
  cv::Mat out(written.size(), CV_32FC1);
  for (int v = 0; v < written.rows; ++v) {
    for (int u = 0; u < written.cols; ++u) {
      const float mm = std::nearbyint(written.at<float>(v, u) * 1000.0f);
      out.at<float>(v, u) = (mm >= 1.0f && mm <= max_mm) ? mm * 0.001f : 0.0f;
    }
  }
  return out;
}

std::vector<RgbdFrame> AllFrames(RgbdSource& s) {
  std::vector<RgbdFrame> frames;
  while (auto f = s.Next()) frames.push_back(std::move(*f));
  return frames;
}

struct PlaybackCase {
  OniDepthCodec codec;
  int width, height;
};

class OniPlayback : public ::testing::TestWithParam<PlaybackCase> {};

TEST_P(OniPlayback, OpenNiPlaysBackExactlyWhatWasWritten) {
  const PlaybackCase c = GetParam();
  constexpr int kFrames = 7;
  PatternSource written_source(kFrames, c.width, c.height);
  PatternSource again(kFrames, c.width, c.height);
  const std::vector<RgbdFrame> written = AllFrames(again);
  const auto path = wftest::FreshTempDir("oni_playback") / "run.oni";
  OniWriterOptions wo;
  wo.depth_codec = c.codec;
  EXPECT_EQ(RecordOni(written_source, path, 0, wo), kFrames);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".partial"));

  const OniFileSummary summary = InspectOniFile(path);
  ASSERT_EQ(summary.streams.size(), 2u);
  EXPECT_EQ(summary.streams[0].name, "Depth");
  EXPECT_EQ(summary.streams[0].codec, c.codec == OniDepthCodec::k16z ? "16zP" : "NONE");
  EXPECT_EQ(summary.streams[1].name, "Image");
  EXPECT_EQ(summary.streams[1].frames, static_cast<uint32_t>(kFrames));
  EXPECT_EQ(summary.max_timestamp_us, (written.back().timestamp.count() + 500) / 1000);

  OpenNi2SourceOptions o;
  o.uri = path.string();
  OpenNi2Source source(o);
  EXPECT_TRUE(source.is_recording());
  EXPECT_EQ(source.recorded_frames(), kFrames);
  const CameraIntrinsics k = source.intrinsics(), want = written[0].intrinsics;
  EXPECT_EQ(k.width, c.width);
  EXPECT_EQ(k.height, c.height);
  EXPECT_NEAR(k.fx, want.fx, 1e-5 * want.fx);  // OpenNI keeps the fields of view as floats
  EXPECT_NEAR(k.fy, want.fy, 1e-5 * want.fy);
  EXPECT_DOUBLE_EQ(k.cx, want.cx);
  EXPECT_DOUBLE_EQ(k.cy, want.cy);

  const std::vector<RgbdFrame> played = AllFrames(source);
  ASSERT_EQ(played.size(), written.size());
  long holes = 0;
  for (size_t i = 0; i < played.size(); ++i) {
    const auto us = (written[i].timestamp.count() + 500) / 1000;
    EXPECT_EQ(played[i].timestamp, std::chrono::microseconds(us)) << "frame " << i;
    EXPECT_EQ(cv::norm(played[i].rgb, written[i].rgb, cv::NORM_INF), 0.0) << "frame " << i;
    const cv::Mat want_depth = ExpectedDepth(written[i].depth_m, c.codec);
    EXPECT_EQ(cv::norm(played[i].depth_m, want_depth, cv::NORM_INF), 0.0) << "frame " << i;
    EXPECT_LE(cv::norm(played[i].depth_m, written[i].depth_m, cv::NORM_INF, played[i].depth_m > 0),
              0.0005 + 1e-6);
    holes += played[i].depth_m.total() - cv::countNonZero(played[i].depth_m);
  }
  EXPECT_GT(holes, 0);
  EXPECT_EQ(played[5].depth_m.at<float>(5, 5), c.codec == OniDepthCodec::k16z ? 0.0f : 40.0f);
  EXPECT_FALSE(source.Next());  // end of the recording, and it stays ended
  EXPECT_FALSE(source.Next());
}

INSTANTIATE_TEST_SUITE_P(Codecs, OniPlayback,
                         ::testing::Values(PlaybackCase{OniDepthCodec::k16z, 640, 480},
                                           PlaybackCase{OniDepthCodec::kUncompressed, 640, 480},
                                           PlaybackCase{OniDepthCodec::k16z, 320, 240},
                                           PlaybackCase{OniDepthCodec::kUncompressed, 161, 121}),
                         [](const auto& info) {
                           return std::string(info.param.codec == OniDepthCodec::k16z ? "z16_" : "raw_") +
                                  std::to_string(info.param.width) + "x" +
                                  std::to_string(info.param.height);
                         });

// OpenNI shares one player per URI; each source must still see every frame, whatever the other reads.
TEST(OpenNi2Source, TwoSourcesOnOneRecordingPlayIndependently) {
  PatternSource s(6, 160, 120);
  const auto path = wftest::FreshTempDir("oni_two") / "six.oni";
  RecordOni(s, path);
  OpenNi2SourceOptions o;
  o.uri = path.string();
  OpenNi2Source a(o), b(o);
  const auto fa = AllFrames(a);
  const auto fb = AllFrames(b);
  ASSERT_EQ(fa.size(), 6u);
  ASSERT_EQ(fb.size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(fa[i].timestamp, fb[i].timestamp);
  OpenNi2Source c(o);  // a slot freed by an ended or destroyed source is reused
  EXPECT_EQ(AllFrames(c).size(), 6u);
}

TEST(OpenNi2Source, MaxFramesStopsEarly) {
  PatternSource s(5, 160, 120);
  const auto path = wftest::FreshTempDir("oni_max") / "five.oni";
  RecordOni(s, path);
  OpenNi2SourceOptions o;
  o.uri = path.string();
  o.max_frames = 2;
  OpenNi2Source source(o);
  EXPECT_EQ(AllFrames(source).size(), 2u);
}

std::filesystem::path WrittenRecording(const std::string& name) {
  PatternSource s(4, 160, 120);
  const auto path = wftest::FreshTempDir(name) / "rec.oni";
  RecordOni(s, path);
  return path;
}

void ExpectPlaybackInputError(const std::filesystem::path& path, const std::string& expected) {
  OpenNi2SourceOptions o;
  o.uri = path.string();
  o.frame_timeout = std::chrono::milliseconds(500);
  try {
    OpenNi2Source source(o);
    while (source.Next()) {
    }
    ADD_FAILURE() << path << ": played without an error";
  } catch (const wf::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(OpenNi2Source, TruncatedRecordingIsAClearInputError) {
  const auto good = WrittenRecording("oni_truncated");
  const auto size = std::filesystem::file_size(good);
  const auto dir = good.parent_path();
  // Inside the header, inside the preamble, inside a frame's payload, just before the End record.
  for (uintmax_t keep : {uintmax_t{10}, uintmax_t{200}, size / 2, size - 10}) {
    const auto cut = dir / ("cut_" + std::to_string(keep) + ".oni");
    std::filesystem::copy_file(good, cut);
    std::filesystem::resize_file(cut, keep);
    ExpectPlaybackInputError(cut, keep == 10 ? "header" : "truncated");
  }
}

TEST(OpenNi2Source, CorruptRecordingIsAClearInputError) {
  const auto good = WrittenRecording("oni_corrupt");
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write = [&](const std::string& name, const std::string& b) {
    const auto p = good.parent_path() / name;
    std::ofstream(p, std::ios::binary) << b;
    return p;
  };
  std::string not_oni = bytes;
  not_oni[1] = 'X';
  ExpectPlaybackInputError(write("magic.oni", not_oni), "not an .oni recording");
  std::string bad_record = bytes;
  const size_t second_frame = bytes.find("NIR", bytes.size() / 2);
  ASSERT_NE(second_frame, std::string::npos);
  bad_record[second_frame] = 'X';
  ExpectPlaybackInputError(write("record.oni", bad_record), "bad magic");
}

TEST(OpenNi2Source, MissingRecordingIsAClearInputError) {
  OpenNi2SourceOptions o;
  o.uri = "/nonexistent/recording.oni";
  try {
    OpenNi2Source s(o);
    FAIL() << "opened a file that does not exist";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/recording.oni"), std::string::npos) << e.what();
  }
}

TEST(OniWriter, RejectsFramesThatBreakTheFormat) {
  const auto dir = wftest::FreshTempDir("oni_reject");
  PatternSource s(2, 160, 120);
  RgbdFrame a = *s.Next(), b = *s.Next();
  {
    OniWriter w(dir / "sizes.oni");
    w.Write(a);
    RgbdFrame other = b;
    other.intrinsics = CameraIntrinsics::FromVerticalFov(160, 120, 1.0);
    EXPECT_THROW(w.Write(other), wf::InputError);
    RgbdFrame earlier = b;
    earlier.timestamp = a.timestamp - std::chrono::milliseconds(1);
    EXPECT_THROW(w.Write(earlier), wf::InputError);
  }  // never finished: nothing is left behind
  EXPECT_FALSE(std::filesystem::exists(dir / "sizes.oni"));
  EXPECT_FALSE(std::filesystem::exists(dir / "sizes.oni.partial"));
  OniWriter empty(dir / "empty.oni");
  EXPECT_THROW(empty.Finish(), wf::InputError);
  EXPECT_THROW(OniWriter(dir / "no/such/folder/x.oni"), wf::InputError);
}

std::string Line(const std::string& out, const std::string& key) {
  const size_t at = out.find(key);
  return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
}

// Real Kinect frames (TUM fr1/xyz) as .oni: OpenNI hands back the same statistics as the log itself
// (its depth is in 1/5000 m, whole millimetres in the .oni: no pixel changes between valid and missing).
TEST(OpenNi2Cli, SharedTumLogAsOniKeepsItsStatistics) {
  WF_REQUIRE_SHARED_DATA("tum_fr1_xyz");
  const auto tum = (wftest::SharedDataDir() / "tum_fr1_xyz").string();
  const auto oni = (wftest::FreshTempDir("oni_fr1") / "fr1_xyz.oni").string();
  auto r = wftest::RunWayfinder({"sensors", "record", "--source", "tum:" + tum, "--format", "oni",
                                 "--out", oni});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto played = wftest::RunWayfinder({"sensors", "info", "oni:" + oni});
  const auto direct = wftest::RunWayfinder({"sensors", "info", "tum:" + tum});
  ASSERT_EQ(played.exit_code, 0) << played.err;
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  for (const char* key : {"intrinsics", "rate", "missing", "depth "}) {
    EXPECT_FALSE(Line(played.out, key).empty()) << played.out;
    EXPECT_EQ(Line(played.out, key), Line(direct.out, key));
  }
  EXPECT_NE(played.out.find("frames      32 read"), std::string::npos) << played.out;
}

TEST(OpenNi2Cli, RecordAsOniThenInspect) {
  const auto dir = wftest::FreshTempDir("oni_cli");
  PatternSource s(3, 320, 240);
  TumWriter tum(dir / "tum");
  while (auto f = s.Next()) tum.Write(*f);
  tum.Finish();
  const auto oni = (dir / "log.oni").string();
  auto r = wftest::RunWayfinder({"sensors", "record", "--source", "tum:" + (dir / "tum").string(),
                                 "--format", "oni", "--out", oni});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("recorded 3 frames"), std::string::npos) << r.out;
  r = wftest::RunWayfinder({"sensors", "info", "oni:" + oni});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("320x240"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames      3 read"), std::string::npos) << r.out;
  const auto from_tum = wftest::RunWayfinder({"sensors", "info", "tum:" + (dir / "tum").string()});
  ASSERT_EQ(from_tum.exit_code, 0) << from_tum.err;
  EXPECT_EQ(Line(r.out, "rate"), Line(from_tum.out, "rate"));
  r = wftest::RunWayfinder({"sensors", "info", oni});  // a bare FILE.oni is a recording too
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = wftest::RunWayfinder({"sensors", "info", "oni:" + (dir / "missing.oni").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.oni"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sensors
