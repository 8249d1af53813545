// Depth images on disk: 16-bit PNG at a fixed number of units per metre, and a colour preview.
//
// Conventions: millimetres (1000 units per metre, what Kinect SDKs and ROS use) and the TUM RGB-D
// benchmark's 5000 units per metre. 0 means no reading in both directions. A depth beyond the format's
// range (65535 units: 65.5 m in mm, 13.1 m in TUM) is written as 0 rather than clamped, so that no
// false reading is made up.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace sensors {

enum class DepthScale : int {
  kMillimetres = 1000,
  kTum = 5000,
};

constexpr double UnitsPerMetre(DepthScale s) { return static_cast<int>(s); }

// CV_32FC1 metres <-> CV_16UC1 units. Rounds to the nearest unit.
cv::Mat DepthToUnits(const cv::Mat& depth_m, DepthScale scale);
cv::Mat UnitsToDepth(const cv::Mat& depth_units, DepthScale scale);
cv::Mat UnitsToDepth(const cv::Mat& depth_units, double units_per_m);  // any unit, e.g. another dataset's

// Writes a 16-bit PNG atomically. Throws wf::InputError naming the path on failure.
void WriteDepthPng(const std::filesystem::path& path, const cv::Mat& depth_m, DepthScale scale);
// The most pixels a side that an image read here may have: a PNG's header is checked before decoding,
// so a file claiming a huge image is refused without allocating it.
constexpr uint32_t kMaxImageSide = 8192;

// Reads a 16-bit greyscale PNG. Throws wf::InputError naming the path when the file is missing,
// unreadable, not a PNG, not 16-bit greyscale, or larger than kMaxImageSide a side.
cv::Mat ReadDepthPng(const std::filesystem::path& path, DepthScale scale);
cv::Mat ReadDepthPng(const std::filesystem::path& path, double units_per_m);
// The same from the file's bytes; messages name `source`.
cv::Mat DecodeDepthPng(std::span<const unsigned char> bytes, DepthScale scale,
                       const std::string& source);
cv::Mat DecodeDepthPng(std::span<const unsigned char> bytes, double units_per_m, const std::string& source);

// A colour-mapped preview (turbo map, near = red, far = blue), pixels with no reading black. The range
// is [min_m, max_m]; pass max_m <= min_m to take it from the valid pixels. Returns CV_8UC3 BGR.
cv::Mat DepthPreview(const cv::Mat& depth_m, double min_m = 0.0, double max_m = 0.0);
void WriteDepthPreviewPng(const std::filesystem::path& path, const cv::Mat& depth_m,
                          double min_m = 0.0, double max_m = 0.0);

// Writes an 8-bit RGB (R, G, B channel order) image as PNG atomically.
void WriteRgbPng(const std::filesystem::path& path, const cv::Mat& rgb);
// Reads a colour image (PNG, JPEG, any format OpenCV reads) as CV_8UC3 R, G, B. Throws wf::InputError
// naming the path when unreadable or, for a PNG, larger than kMaxImageSide a side (other formats are
// held to OpenCV's own limit, 2^30 pixels).
cv::Mat ReadRgbImage(const std::filesystem::path& path);
// The same from the file's bytes; messages name `source`.
cv::Mat DecodeRgbImage(std::span<const unsigned char> bytes, const std::string& source);

// Encodes `image` in the format of `path`'s extension (.png, .jpg, ...) and writes it atomically.
void WriteImageAtomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace sensors
