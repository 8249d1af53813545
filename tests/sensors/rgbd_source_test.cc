// The contract RgbdSource::Next() enforces on every backend, shown with a scripted source.
#include "sensors/rgbd_source.h"

#include <gtest/gtest.h>

#include <deque>

#include "common/error.h"

namespace sensors {
namespace {

class ScriptedSource : public RgbdSource {
 public:
  explicit ScriptedSource(std::deque<RgbdFrame> frames) : frames_(std::move(frames)) {}
  std::string name() const override { return "scripted"; }
  CameraIntrinsics intrinsics() const override { return Intrinsics(); }
  static CameraIntrinsics Intrinsics() { return CameraIntrinsics::FromVerticalFov(8, 6, 0.8); }

 private:
  std::optional<RgbdFrame> DoNext() override {
    if (frames_.empty()) return std::nullopt;
    RgbdFrame f = frames_.front();
    frames_.pop_front();
    return f;
  }
  std::deque<RgbdFrame> frames_;
};

RgbdFrame Good(int64_t t_ms) {
  RgbdFrame f;
  f.timestamp = std::chrono::milliseconds(t_ms);
  f.intrinsics = ScriptedSource::Intrinsics();
  f.rgb = cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  f.depth_m = cv::Mat(6, 8, CV_32FC1, cv::Scalar(1.5f));
  return f;
}

TEST(RgbdSource, PassesConformingFramesAndEndsCleanly) {
  ScriptedSource s({Good(0), Good(33), Good(33)});
  EXPECT_TRUE(s.Next());
  EXPECT_TRUE(s.Next());
  EXPECT_TRUE(s.Next());
  EXPECT_FALSE(s.Next());
}

TEST(RgbdSource, RejectsTimestampsGoingBackwards) {
  ScriptedSource s({Good(33), Good(0)});
  EXPECT_TRUE(s.Next());
  EXPECT_THROW(s.Next(), wf::InputError);
}

TEST(RgbdSource, RejectsWrongSizesTypesAndDepthValues) {
  RgbdFrame wrong_size = Good(0);
  wrong_size.depth_m = cv::Mat(5, 8, CV_32FC1, cv::Scalar(1.0f));
  RgbdFrame wrong_type = Good(0);
  wrong_type.rgb = cv::Mat(6, 8, CV_8UC1, cv::Scalar(0));
  RgbdFrame negative = Good(0);
  negative.depth_m.at<float>(2, 3) = -0.5f;
  RgbdFrame nan = Good(0);
  nan.depth_m.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  for (const RgbdFrame& f : {wrong_size, wrong_type, negative, nan}) {
    ScriptedSource s({f});
    EXPECT_THROW(s.Next(), wf::InputError);
  }
  try {
    ScriptedSource s({negative});
    s.Next();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "scripted: frame at t = 0.000000 s: depth at (3, 2) is not a finite value >= 0");
  }
}

}  // namespace
}  // namespace sensors
