// Writes the seed corpus for depth_png_fuzz: small 16-bit depth PNGs as WriteDepthPng writes them
// (ramps, no-reading holes, interlaced), PNGs of the wrong kind (8-bit, colour, 16-bit colour), a
// header that claims 100000 x 100000 pixels, truncated files, and, when the shared TUM fr1/xyz
// folder is given and present, a crop of one of its depth frames re-encoded and one whole frame
// (written into DIR, a build folder: the shared files never enter the repository). Usage:
// make_seeds DIR [TUM_LOG_DIR]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "fuzz/seed_writer.h"

namespace fs = std::filesystem;

namespace {

void PutBe32(std::vector<unsigned char>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

void Chunk(std::vector<unsigned char>& png, const char* type,
           const std::vector<unsigned char>& body) {
  PutBe32(png, static_cast<uint32_t>(body.size()));
  std::vector<unsigned char> typed(type, type + 4);
  typed.insert(typed.end(), body.begin(), body.end());
  png.insert(png.end(), typed.begin(), typed.end());
  PutBe32(png, static_cast<uint32_t>(crc32(0, typed.data(), static_cast<uInt>(typed.size()))));
}

// A well-formed PNG whose header claims width x height 16-bit grey pixels but whose data is a few
// rows.
std::vector<unsigned char> ClaimedSizePng(uint32_t width, uint32_t height) {
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<unsigned char> ihdr;
  PutBe32(ihdr, width);
  PutBe32(ihdr, height);
  ihdr.insert(ihdr.end(),
              {16, 0, 0, 0, 0});  // bit depth, grey, deflate, adaptive filter, no interlace
  Chunk(png, "IHDR", ihdr);
  std::vector<unsigned char> raw(4096, 0);
  std::vector<unsigned char> z(compressBound(raw.size()));
  uLongf z_size = z.size();
  compress(z.data(), &z_size, raw.data(), raw.size());
  z.resize(z_size);
  Chunk(png, "IDAT", z);
  Chunk(png, "IEND", {});
  return png;
}

}  // namespace

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv, "TUM_LOG_DIR");
  auto encode = [&](const cv::Mat& m, std::vector<int> params = {}) {
    std::vector<unsigned char> png;
    cv::imencode(".png", m, png, params);
    seeds.Write(png);
    return png;
  };

  cv::Mat ramp(24, 32, CV_16UC1);
  for (int r = 0; r < ramp.rows; ++r) {
    for (int c = 0; c < ramp.cols; ++c)
      ramp.at<uint16_t>(r, c) = static_cast<uint16_t>(r * 2000 + c * 37);
  }
  ramp(cv::Rect(4, 4, 6, 5)).setTo(0);  // no reading
  const std::vector<unsigned char> ramp_png = encode(ramp);
  encode(ramp, {cv::IMWRITE_PNG_COMPRESSION, 0});
  encode(ramp, {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
  encode(cv::Mat(1, 1, CV_16UC1, cv::Scalar(65535)));
  encode(cv::Mat(3, 2, CV_16UC1, cv::Scalar(5000)));
  encode(cv::Mat(4, 4, CV_8UC1, cv::Scalar(7)));
  encode(cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  encode(cv::Mat(4, 4, CV_16UC3, cv::Scalar(1000, 2000, 3000)));
  encode(cv::Mat(4, 4, CV_16UC4, cv::Scalar(1000, 2000, 3000, 65535)));
  seeds.Write(ClaimedSizePng(100000, 100000));
  seeds.Write(ClaimedSizePng(32, 24));
  seeds.Write(std::span(ramp_png).first(ramp_png.size() / 2));
  seeds.Write(std::span(ramp_png).first(33));  // header only

  if (seeds.data_dir()) {
    const fs::path depth_dir = *seeds.data_dir() / "depth";
    std::vector<fs::path> frames;
    if (fs::is_directory(depth_dir)) {
      for (const auto& e : fs::directory_iterator(depth_dir)) frames.push_back(e.path());
    }
    std::sort(frames.begin(), frames.end());
    if (frames.empty()) {
      std::printf("make_seeds: %s absent: generated seeds only\n", depth_dir.c_str());
    } else {
      const cv::Mat real = cv::imread(frames.front().string(), cv::IMREAD_UNCHANGED);
      if (!real.empty() && real.cols >= 64 && real.rows >= 48) {
        encode(real(cv::Rect(real.cols / 2 - 32, real.rows / 2 - 24, 64, 48)).clone());
      }
      fs::copy_file(frames.front(), seeds.dir() / "shared_depth.png");
    }
  }
  return seeds.Finish();
}
