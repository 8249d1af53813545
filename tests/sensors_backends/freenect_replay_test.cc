// The libfreenect backend fed by libfreenect's own replay library (fakenect). ctest runs this binary with
// LD_LIBRARY_PATH pointing at /usr/lib/x86_64-linux-gnu/fakenect, so the libfreenect.so that
// FreenectSource calls is fakenect's: frames take the same API path as from a live device. One dump per
// process (fakenect keeps its index open across contexts).
#include "sensors/freenect_source.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <dlfcn.h>
#include <link.h>

#include "common/error.h"
#include "sensors/fakenect.h"

namespace sensors {
namespace {

std::filesystem::path DumpPath() {
  const char* p = std::getenv("FAKENECT_PATH");
  return p ? std::filesystem::path(p) : std::filesystem::path();
}

// The libfreenect actually loaded into this process.
std::string LoadedFreenect() {
  std::string found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("libfreenect.so") != std::string::npos) *static_cast<std::string*>(data) = name;
        return 0;
      },
      &found);
  return found;
}

// Frames from libfreenect must equal the dump decoded independently, in INDEX order.
void ExpectReplayMatchesDump(const FreenectSourceOptions& options, size_t expected_frames,
                             double min_m, double max_m) {
  const auto dir = DumpPath();
  ASSERT_NE(LoadedFreenect().find("fakenect"), std::string::npos)
      << "not running under fakenect: " << LoadedFreenect();
  FakenectDumpOptions dump_options;
  dump_options.intrinsics = options.intrinsics;
  FakenectDumpSource reference(dir, dump_options);
  ASSERT_EQ(reference.frame_count(), expected_frames);
  const auto index = ReadFakenectIndex(dir);
  std::vector<uint32_t> depth_ticks;
  for (const auto& e : index) {
    if (e.type == 'd') depth_ticks.push_back(e.ticks);
  }
  // Depth before the first RGB is skipped by both: align to the reference's first frame.
  const size_t skipped = depth_ticks.size() - expected_frames;

  FreenectSource kinect(options);
  size_t n = 0;
  while (auto f = kinect.Next()) {
    auto want = reference.Next();
    ASSERT_TRUE(want) << "more frames from libfreenect than in the dump";
    // Order: device clock of the n-th depth file, from the first frame, at 60 MHz.
    const double t_s = static_cast<uint32_t>(depth_ticks[skipped + n] - depth_ticks[skipped]) /
                       kKinectTicksPerSecond;
    EXPECT_NEAR(f->timestamp.count() * 1e-9, t_s, 1e-6) << "frame " << n;
    EXPECT_EQ(cv::norm(f->depth_m, want->depth_m, cv::NORM_INF), 0.0) << "frame " << n;
    EXPECT_EQ(cv::norm(f->rgb, want->rgb, cv::NORM_INF), 0.0) << "frame " << n;
    double lo, hi;
    cv::minMaxLoc(f->depth_m, &lo, &hi, nullptr, nullptr, f->depth_m > 0.0f);
    EXPECT_GE(lo, min_m);
    EXPECT_LE(hi, max_m);
    ++n;
  }
  EXPECT_EQ(n, expected_frames);
  EXPECT_FALSE(kinect.Next());
  ASSERT_TRUE(kinect.gravity_camera());
  if (std::filesystem::exists(DumpPath() / "wayfinder_camera.txt")) {
    // FakenectWriter stored gravity for a level camera: (0, 1, 0) in x right, y down, z forward.
    EXPECT_TRUE(kinect.gravity_camera()->isApprox(Eigen::Vector3d(0, 1, 0), 1e-3));
  } else {
    // The shared recording: the device stood nearly level (accelerometer 9, 814, 17 counts).
    EXPECT_GT(kinect.gravity_camera()->y(), 0.99);
  }
}

TEST(FreenectReplay, SharedKinectRecordingThroughLibfreenect) {
  const auto dir = DumpPath();
  if (dir.empty() || !std::filesystem::exists(dir / "INDEX.txt") ||
      dir.filename() != "session") {
    GTEST_SKIP() << "FAKENECT_PATH is not the shared kinect1_fakenect/session dump: skipping";
  }
  FreenectSourceOptions o;
  o.event_error_ends_stream = true;  // the frame count is fakenect's, not a limit of ours
  ExpectReplayMatchesDump(o, 20, 0.4, 8.0);
}

TEST(FreenectReplay, SyntheticDumpThroughLibfreenect) {
  const auto dir = DumpPath();
  if (dir.empty() || !std::filesystem::exists(dir / "wayfinder_camera.txt")) {
    GTEST_SKIP() << "FAKENECT_PATH is not a dump written by FakenectWriter: skipping";
  }
  FreenectSourceOptions o;
  o.event_error_ends_stream = true;
  o.intrinsics = ReadFakenectCameraFile(dir);
  ExpectReplayMatchesDump(o, 12, 0.99, 2.2);
}

TEST(FreenectReplay, StopMidStreamEndsCleanly) {
  const auto dir = DumpPath();
  if (dir.empty()) GTEST_SKIP() << "FAKENECT_PATH not set";
  // Its own process (ctest freenect_stop_mid_stream): fakenect's index is per process.
  FreenectSourceOptions o;
  if (std::filesystem::exists(dir / "wayfinder_camera.txt")) o.intrinsics = ReadFakenectCameraFile(dir);
  FreenectSource kinect(o);
  ASSERT_TRUE(kinect.Next());
  ASSERT_TRUE(kinect.Next());
  kinect.Stop();
  EXPECT_FALSE(kinect.Next());
  kinect.Stop();  // idempotent
}

}  // namespace
}  // namespace sensors

namespace sensors {
namespace {

// Run without fakenect (ctest freenect_absent_device): the real libfreenect, no Kinect on CI.
TEST(FreenectLive, AbsentDeviceIsAClearEnvironmentError) {
  if (std::getenv("FAKENECT_PATH")) GTEST_SKIP() << "running under fakenect";
  try {
    FreenectSource kinect;
    GTEST_SKIP() << "a Kinect is plugged in: nothing to check";
  } catch (const wf::EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("no Kinect v1 found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sensors
