// Statistics that characterise a depth sensor from its frames alone (no ground truth), used by
// `wayfinder sensors compare` to put real and simulated Kinect frames side by side.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sensors/rgbd_frame.h"

namespace sensors {

struct DepthStats {
  static constexpr std::array<double, 6> kRangeEdges_m = {0.0, 1.0, 2.0, 3.0, 4.0, 1e9};
  // Per range bin [edge_i, edge_i+1): pixels and missing pixels. A missing pixel's range is the larger of
  // the nearest valid depths left and right of it on its row (within 32 px: the background side, where
  // shadows and edge losses fall); missing pixels with neither go to `missing_unknown`.
  std::array<long, 5> pixels{}, missing{};
  long missing_unknown = 0, total_pixels = 0, total_missing = 0;
  // Distinct depth values seen (for quantisation steps).
  std::vector<float> values;
  // Per 16x16 patch without missing pixels: mean depth and RMS residual about a plane fitted as
  // 1/z = a u + b v + c (exact for a plane seen by a pinhole camera), in metres (z^2 * residual);
  // patches with an RMS above 3 % of their depth are not planes and are left out.
  std::vector<std::pair<float, float>> patch_noise;
  // Missing runs (at most 60 px: a Kinect shadow is narrower) on a row between a near and a far valid
  // pixel (far > 1.1 near): widths in pixels, split by the side of the near (foreground) surface.
  std::vector<int> band_left_of_foreground_px, band_right_of_foreground_px;

  void Add(const cv::Mat& depth_m);
  // Median gap between consecutive distinct depth values within +-5 % of z_m; 0 when too few values.
  double QuantisationStep(double z_m) const;
  // Median patch residual for patches with mean depth within +-0.25 m of z_m; 0 when none.
  double PlaneNoise(double z_m, size_t* patches = nullptr) const;
};

}  // namespace sensors
