#include <cmath>

#include "tests/conformance/conformance.h"

namespace conformance {

void LinkConformanceChecks() {}

namespace {

#define MAKE_OR_SKIP(var)                                           \
  std::string reason;                                               \
  auto var = GetParam().make(&reason);                              \
  if (!var) GTEST_SKIP() << GetParam().name << ": " << reason

TEST_P(RgbdSourceConformance, FramesMatchTheContract) {
  MAKE_OR_SKIP(source);
  const sensors::CameraIntrinsics k = source->intrinsics();
  EXPECT_NO_THROW(k.Validate());
  EXPECT_FALSE(source->name().empty());
  long frames = 0, valid_total = 0;
  std::optional<sensors::Timestamp> last;
  while (auto f = source->Next()) {
    ++frames;
    EXPECT_EQ(f->intrinsics, k) << "frame " << frames;
    ASSERT_EQ(f->rgb.type(), CV_8UC3);
    ASSERT_EQ(f->depth_m.type(), CV_32FC1);
    EXPECT_EQ(f->rgb.cols, k.width);
    EXPECT_EQ(f->rgb.rows, k.height);
    EXPECT_EQ(f->depth_m.cols, k.width);
    EXPECT_EQ(f->depth_m.rows, k.height);
    // Metres: valid readings lie in what an indoor RGB-D sensor can see (a millimetre or TUM-unit
    // mix-up gives hundreds or thousands); 0 = no reading, never negative or NaN.
    std::vector<float> valid;
    for (int v = 0; v < f->depth_m.rows; ++v) {
      const float* row = f->depth_m.ptr<float>(v);
      for (int u = 0; u < f->depth_m.cols; ++u) {
        ASSERT_TRUE(std::isfinite(row[u]) && row[u] >= 0.0f);
        if (row[u] > 0) valid.push_back(row[u]);
      }
    }
    valid_total += static_cast<long>(valid.size());
    if (!valid.empty()) {
      std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
      EXPECT_GT(valid[valid.size() / 2], 0.1f);
      EXPECT_LT(valid[valid.size() / 2], 20.0f);
    }
    if (last) {
      EXPECT_GE(f->timestamp, *last);
    }
    last = f->timestamp;
  }
  EXPECT_GT(frames, 0);
  if (GetParam().expected_frames >= 0) {
    EXPECT_EQ(frames, GetParam().expected_frames);
  }
  EXPECT_GT(valid_total, 0) << "no depth reading in any frame";
  // End of stream is sticky and quiet.
  EXPECT_FALSE(source->Next());
  EXPECT_FALSE(source->Next());
}

TEST_P(RgbdSourceConformance, SameSourceTwiceGivesTheSameFrames) {
  MAKE_OR_SKIP(a);
  auto b = GetParam().make(&reason);
  ASSERT_TRUE(b);
  auto fa = a->Next();
  auto fb = b->Next();
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(fa->timestamp, fb->timestamp);
  EXPECT_EQ(cv::norm(fa->depth_m, fb->depth_m, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace conformance
