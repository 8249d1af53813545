// libFuzzer target for the depth PNG reader (sensors/depth_io.h DecodeDepthPng, which ReadDepthPng
// calls on a file's bytes), and for the colour reader (DecodeRgbImage) on PNGs. The decoding itself
// is OpenCV's and libpng's (not instrumented here); what is fuzzed is our checks around it.
//
// Properties checked, besides "no crash, no out-of-bounds read, no UB, no huge allocation" (ASan,
// UBSan, -rss_limit_mb):
//  - the reader either returns or throws wf::InputError whose one-line message starts with the
//    source name; cv::Exception or any other exception escapes and libFuzzer reports it;
//  - a colour image read is CV_8UC3 within the size limit;
//  - a depth read is CV_32FC1, within the size limit, finite, in [0, 65535 / 5000] m;
//  - written back with WriteDepthPng's encoding it decodes to the same depths, bit for bit.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "sensors/depth_io.h"

namespace {

using fuzz::Check;
using fuzz::CheckMessage;

constexpr int kMaxSide = static_cast<int>(sensors::kMaxImageSide);

void FuzzRgb(std::span<const unsigned char> bytes) {
  cv::Mat rgb;
  try {
    rgb = sensors::DecodeRgbImage(bytes, "c.png");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "c.png");
    return;
  }
  Check(rgb.type() == CV_8UC3 && !rgb.empty(), "CV_8UC3, not empty");
  Check(rgb.cols <= kMaxSide && rgb.rows <= kMaxSide, "within the size limit");
}

void FuzzDepth(std::span<const unsigned char> bytes) {
  using sensors::DepthScale;
  cv::Mat depth;
  try {
    depth = sensors::DecodeDepthPng(bytes, DepthScale::kTum, "d.png");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "d.png");
    return;
  }
  Check(depth.type() == CV_32FC1 && !depth.empty(), "CV_32FC1, not empty");
  Check(depth.cols <= kMaxSide && depth.rows <= kMaxSide, "within the size limit");
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      Check(std::isfinite(row[c]) && row[c] >= 0.0f && row[c] <= 65535.0f / 5000.0f,
            "depth in range");
    }
  }
  std::vector<unsigned char> png;
  Check(cv::imencode(".png", sensors::DepthToUnits(depth, DepthScale::kTum), png), "re-encodes");
  const cv::Mat back = sensors::DecodeDepthPng(png, DepthScale::kTum, "again.png");
  Check(back.size() == depth.size() && cv::countNonZero(back != depth) == 0, "round trip is exact");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const unsigned char> bytes(data, size);
  FuzzDepth(bytes);
  // The colour reader takes any format OpenCV reads; only PNGs go to it here, so that what is
  // fuzzed is our header check rather than OpenCV's other decoders.
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size >= 8 && std::equal(kSignature, kSignature + 8, data)) FuzzRgb(bytes);
  return 0;
}
