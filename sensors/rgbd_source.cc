#include "sensors/rgbd_source.h"

#include <cmath>

#include "common/error.h"

namespace sensors {

std::optional<RgbdFrame> RgbdSource::Next() {
  std::optional<RgbdFrame> frame = DoNext();
  if (!frame) return frame;
  const CameraIntrinsics k = intrinsics();
  auto fail = [&](const std::string& what) {
    throw wf::InputError(name() + ": frame at t = " +
                         std::to_string(frame->timestamp.count() * 1e-9) + " s: " + what);
  };
  if (frame->intrinsics != k) fail("intrinsics differ from the source's");
  if (frame->rgb.type() != CV_8UC3 || frame->rgb.rows != k.height || frame->rgb.cols != k.width) {
    fail("rgb is not " + std::to_string(k.width) + "x" + std::to_string(k.height) + " CV_8UC3");
  }
  if (frame->depth_m.type() != CV_32FC1 || frame->depth_m.rows != k.height ||
      frame->depth_m.cols != k.width) {
    fail("depth is not " + std::to_string(k.width) + "x" + std::to_string(k.height) + " CV_32FC1");
  }
  for (int r = 0; r < frame->depth_m.rows; ++r) {
    const float* row = frame->depth_m.ptr<float>(r);
    for (int c = 0; c < frame->depth_m.cols; ++c) {
      if (!(row[c] >= 0.0f) || !std::isfinite(row[c])) {
        fail("depth at (" + std::to_string(c) + ", " + std::to_string(r) +
             ") is not a finite value >= 0");
      }
    }
  }
  if (last_timestamp_ && frame->timestamp < *last_timestamp_) fail("timestamp went backwards");
  last_timestamp_ = frame->timestamp;
  return frame;
}

}  // namespace sensors
