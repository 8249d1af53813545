// libFuzzer target for the depth PNG reader (sensors/depth_io.h DecodeDepthPng, which ReadDepthPng
// calls on a file's bytes). The decoding itself is OpenCV's and libpng's (not instrumented here);
// what is fuzzed is our checks around it.
//
// Properties checked, besides "no crash, no out-of-bounds read, no UB, no huge allocation" (ASan,
// UBSan, -rss_limit_mb):
//  - the reader either returns or throws wf::InputError whose one-line message starts with the
//    source name; cv::Exception or any other exception escapes and libFuzzer reports it;
//  - a depth read is CV_32FC1, within the size limit, finite, in [0, 65535 / 5000] m;
//  - written back with WriteDepthPng's encoding it decodes to the same depths, bit for bit.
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
#include "sensors/depth_io.h"

namespace {

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "depth_png_fuzz: property failed: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using sensors::DepthScale;
  cv::Mat depth;
  try {
    depth = sensors::DecodeDepthPng(std::span<const unsigned char>(data, size), DepthScale::kTum,
                                    "d.png");
  } catch (const wf::InputError& e) {
    const std::string m = e.what();
    Check(m.rfind("d.png:", 0) == 0, "message starts with the source name");
    Check(m.find('\n') == std::string::npos, "message is one line");
    return 0;
  }
  Check(depth.type() == CV_32FC1 && !depth.empty(), "CV_32FC1, not empty");
  Check(depth.cols <= sensors::kMaxDepthImageSide && depth.rows <= sensors::kMaxDepthImageSide,
        "within the size limit");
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
  return 0;
}
