#include "sensors/depth_io.h"

#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

namespace sensors {

cv::Mat DepthToUnits(const cv::Mat& depth_m, DepthScale scale) {
  WF_DEMAND(depth_m.type() == CV_32FC1);
  const double k = UnitsPerMetre(scale);
  cv::Mat units(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    uint16_t* out = units.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double u = std::round(static_cast<double>(in[c]) * k);
      out[c] = (std::isfinite(u) && u > 0.0 && u <= 65535.0) ? static_cast<uint16_t>(u) : 0;
    }
  }
  return units;
}

cv::Mat UnitsToDepth(const cv::Mat& depth_units, DepthScale scale) {
  WF_DEMAND(depth_units.type() == CV_16UC1);
  cv::Mat depth_m;
  depth_units.convertTo(depth_m, CV_32FC1, 1.0 / UnitsPerMetre(scale));
  return depth_m;
}

void WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw wf::InputError(path.string() + ": cannot encode image: " + e.what());
  }
  if (!ok) throw wf::InputError(path.string() + ": cannot encode image");
  wf::WriteFileAtomically(path, bytes);
}

void WriteDepthPng(const std::filesystem::path& path, const cv::Mat& depth_m, DepthScale scale) {
  WriteImageAtomically(path, DepthToUnits(depth_m, scale));
}

cv::Mat ReadDepthPng(const std::filesystem::path& path, DepthScale scale) {
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(path.string() + ": depth image not found");
  }
  const cv::Mat units = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (units.empty()) throw wf::InputError(path.string() + ": not a readable image");
  if (units.type() != CV_16UC1) {
    throw wf::InputError(path.string() +
                         ": depth image must be 16-bit single-channel, got type " +
                         cv::typeToString(units.type()));
  }
  return UnitsToDepth(units, scale);
}

cv::Mat DepthPreview(const cv::Mat& depth_m, double min_m, double max_m) {
  WF_DEMAND(depth_m.type() == CV_32FC1);
  const cv::Mat valid = depth_m > 0.0f;
  if (max_m <= min_m) {
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(depth_m, &lo, &hi, nullptr, nullptr, valid);
    min_m = lo;
    max_m = hi > lo ? hi : lo + 1.0;
  }
  cv::Mat gray;
  // Near = 255 so that the turbo map puts near in red and far in blue.
  depth_m.convertTo(gray, CV_8UC1, -255.0 / (max_m - min_m), 255.0 * max_m / (max_m - min_m));
  cv::Mat colour;
  cv::applyColorMap(gray, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar::all(0), ~valid);
  return colour;
}

void WriteDepthPreviewPng(const std::filesystem::path& path, const cv::Mat& depth_m, double min_m,
                          double max_m) {
  WriteImageAtomically(path, DepthPreview(depth_m, min_m, max_m));
}

void WriteRgbPng(const std::filesystem::path& path, const cv::Mat& rgb) {
  WF_DEMAND(rgb.type() == CV_8UC3);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  WriteImageAtomically(path, bgr);
}

cv::Mat ReadRgbImage(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(path.string() + ": image not found");
  }
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw wf::InputError(path.string() + ": not a readable image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace sensors
