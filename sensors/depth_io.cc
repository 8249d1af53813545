#include "sensors/depth_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

namespace sensors {

namespace {

struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
};

/* The PNG header, read before anything is decoded so that a file claiming a huge image costs nothing:
   8 signature bytes, then the IHDR chunk (length 13, "IHDR", width and height big-endian, bit depth,
   colour type). libpng checks the rest. std::nullopt when the bytes are not a PNG at all. */
std::optional<PngHeader> ReadPngHeader(std::span<const unsigned char> bytes,
                                       const std::string& source) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char kIhdr[8] = {0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  if (bytes.size() < 8 || !std::equal(kSignature, kSignature + 8, bytes.begin())) return std::nullopt;
  if (bytes.size() < 26 || !std::equal(kIhdr, kIhdr + 8, bytes.begin() + 8)) {
    throw wf::InputError(source + ": not a readable PNG (no IHDR header)");
  }
  auto be32 = [&](size_t at) {
    return uint32_t{bytes[at]} << 24 | uint32_t{bytes[at + 1]} << 16 | uint32_t{bytes[at + 2]} << 8 |
           uint32_t{bytes[at + 3]};
  };
  return PngHeader{be32(16), be32(20), bytes[24], bytes[25]};
}

void CheckImageSize(const PngHeader& h, const std::string& source, const char* what) {
  if (h.width < 1 || h.height < 1 || h.width > kMaxImageSide || h.height > kMaxImageSide) {
    throw wf::InputError(source + ": PNG header says " + std::to_string(h.width) + "x" +
                         std::to_string(h.height) + " pixels: " + what + " may have 1 to " +
                         std::to_string(kMaxImageSide) + " pixels a side");
  }
}

// cv::imdecode with its exceptions (OpenCV's own size limit, decoder failures) as bad input.
cv::Mat Decode(std::span<const unsigned char> bytes, int flags, const std::string& source) {
  // cv::Mat takes the byte count as an int; a real 8192 x 8192 image file is well under this.
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    throw wf::InputError(source + ": file of " + std::to_string(bytes.size()) + " bytes is too large");
  }
  // imdecode takes a non-const Mat header but only reads it.
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                       const_cast<unsigned char*>(bytes.data()));
  try {
    return bytes.empty() ? cv::Mat() : cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    throw wf::InputError(source + ": cannot decode the image (" + e.err + ")");
  }
}

}  // namespace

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
  return UnitsToDepth(depth_units, UnitsPerMetre(scale));
}

cv::Mat UnitsToDepth(const cv::Mat& depth_units, double units_per_m) {
  WF_DEMAND(depth_units.type() == CV_16UC1 && units_per_m > 0);
  cv::Mat depth_m;
  depth_units.convertTo(depth_m, CV_32FC1, 1.0 / units_per_m);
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
  return ReadDepthPng(path, UnitsPerMetre(scale));
}

cv::Mat ReadDepthPng(const std::filesystem::path& path, double units_per_m) {
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(path.string() + ": depth image not found");
  }
  const std::string bytes = wf::ReadWholeFile(path);
  return DecodeDepthPng(
      std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()),
      units_per_m, path.string());
}

cv::Mat DecodeDepthPng(std::span<const unsigned char> bytes, DepthScale scale, const std::string& source) {
  return DecodeDepthPng(bytes, UnitsPerMetre(scale), source);
}

cv::Mat DecodeDepthPng(std::span<const unsigned char> bytes, double units_per_m, const std::string& source) {
  const std::optional<PngHeader> header = ReadPngHeader(bytes, source);
  if (!header) throw wf::InputError(source + ": not a PNG image");
  CheckImageSize(*header, source, "a depth image");
  if (header->bit_depth != 16 || header->colour_type != 0) {
    const int c = header->colour_type;
    const char* kind = c == 0   ? "greyscale"
                       : c == 2 ? "RGB"
                       : c == 3 ? "palette"
                       : c == 4 ? "greyscale with alpha"
                       : c == 6 ? "RGB with alpha"
                                : "unknown colour type";
    throw wf::InputError(source + ": PNG is " + std::to_string(header->bit_depth) + "-bit " + kind +
                         ": a depth image must be 16-bit greyscale");
  }
  const cv::Mat units = Decode(bytes, cv::IMREAD_UNCHANGED, source);
  if (units.empty()) throw wf::InputError(source + ": not a readable PNG (truncated or corrupt)");
  if (units.type() != CV_16UC1) {
    throw wf::InputError(source + ": depth image must be 16-bit single-channel, got type " +
                         cv::typeToString(units.type()));
  }
  return UnitsToDepth(units, units_per_m);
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
  const std::string bytes = wf::ReadWholeFile(path);
  return DecodeRgbImage(
      std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()),
      path.string());
}

cv::Mat DecodeRgbImage(std::span<const unsigned char> bytes, const std::string& source) {
  if (const std::optional<PngHeader> header = ReadPngHeader(bytes, source)) {
    CheckImageSize(*header, source, "an image");
  }
  const cv::Mat bgr = Decode(bytes, cv::IMREAD_COLOR, source);
  if (bgr.empty()) throw wf::InputError(source + ": not a readable image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace sensors
