#include "sensors/depth_stats.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace sensors {
namespace {

int RangeBin(float z) {
  for (int i = 0; i + 1 < static_cast<int>(DepthStats::kRangeEdges_m.size()); ++i) {
    if (z < DepthStats::kRangeEdges_m[i + 1]) return i;
  }
  return 4;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

void DepthStats::Add(const cv::Mat& depth_m) {
  constexpr int kSearch = 32, kPatch = 16, kMaxBandPx = 60;
  constexpr double kMaxPlaneResidual = 0.03;  // 3x the model's sigma at 4 m, relative
  const int rows = depth_m.rows, cols = depth_m.cols;
  std::vector<float> row_values;
  for (int v = 0; v < rows; ++v) {
    const float* z = depth_m.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      ++total_pixels;
      if (z[u] > 0) {
        ++pixels[RangeBin(z[u])];
        row_values.push_back(z[u]);
        continue;
      }
      ++total_missing;
      float left = 0, right = 0;
      for (int k = u - 1; k >= std::max(0, u - kSearch); --k) {
        if (z[k] > 0) {
          left = z[k];
          break;
        }
      }
      for (int k = u + 1; k < std::min(cols, u + kSearch + 1); ++k) {
        if (z[k] > 0) {
          right = z[k];
          break;
        }
      }
      const float range = std::max(left, right);
      if (range > 0) {
        const int b = RangeBin(range);
        ++pixels[b];
        ++missing[b];
      } else {
        ++missing_unknown;
      }
    }
    // Missing runs between two valid pixels on this row.
    int u = 0;
    while (u < cols) {
      if (z[u] > 0) {
        ++u;
        continue;
      }
      const int start = u;
      while (u < cols && !(z[u] > 0)) ++u;
      if (start == 0 || u == cols) continue;
      const float zl = z[start - 1], zr = z[u];
      const int width = u - start;
      if (width > kMaxBandPx) continue;
      if (zl > 1.1f * zr) band_left_of_foreground_px.push_back(width);  // near surface on the right
      if (zr > 1.1f * zl) band_right_of_foreground_px.push_back(width);
    }
  }
  std::sort(row_values.begin(), row_values.end());
  row_values.erase(std::unique(row_values.begin(), row_values.end()), row_values.end());
  std::vector<float> merged;
  std::set_union(values.begin(), values.end(), row_values.begin(), row_values.end(),
                 std::back_inserter(merged));
  values.swap(merged);

  for (int v0 = 0; v0 + kPatch <= rows; v0 += kPatch) {
    for (int u0 = 0; u0 + kPatch <= cols; u0 += kPatch) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      bool complete = true;
      double sum_z = 0;
      for (int v = v0; v < v0 + kPatch && complete; ++v) {
        const float* z = depth_m.ptr<float>(v);
        for (int u = u0; u < u0 + kPatch; ++u) {
          if (!(z[u] > 0)) {
            complete = false;
            break;
          }
          const Eigen::Vector3d x(u - u0, v - v0, 1.0);
          A += x * x.transpose();
          b += x / z[u];
          sum_z += z[u];
        }
      }
      if (!complete) continue;
      const Eigen::Vector3d p = A.ldlt().solve(b);
      // Residuals in inverse depth, scaled to metres by z^2 (d(1/z) = -dz / z^2): stable where a
      // patch straddles an edge and the fitted inverse depth nears 0.
      double sum2 = 0;
      for (int v = v0; v < v0 + kPatch; ++v) {
        const float* z = depth_m.ptr<float>(v);
        for (int u = u0; u < u0 + kPatch; ++u) {
          const double r = 1.0 / z[u] - (p[0] * (u - u0) + p[1] * (v - v0) + p[2]);
          sum2 += r * r;
        }
      }
      const double z_mean = sum_z / (kPatch * kPatch);
      const double rms_m = z_mean * z_mean * std::sqrt(sum2 / (kPatch * kPatch));
      if (rms_m > kMaxPlaneResidual * z_mean) continue;  // not a plane (an edge, a corner)
      patch_noise.emplace_back(static_cast<float>(z_mean),
                               static_cast<float>(z_mean * z_mean * std::sqrt(sum2 / (kPatch * kPatch))));
    }
  }
}

double DepthStats::QuantisationStep(double z_m) const {
  std::vector<double> gaps;
  auto lo = std::lower_bound(values.begin(), values.end(), static_cast<float>(z_m * 0.95));
  for (auto it = lo; it + 1 != values.end() && *(it + 1) <= z_m * 1.05; ++it) {
    gaps.push_back(*(it + 1) - *it);
  }
  return gaps.size() < 3 ? 0.0 : Median(gaps);
}

double DepthStats::PlaneNoise(double z_m, size_t* patches) const {
  std::vector<double> r;
  for (const auto& [z, rms] : patch_noise) {
    if (std::abs(z - z_m) <= 0.25) r.push_back(rms);
  }
  if (patches) *patches = r.size();
  return Median(r);
}

}  // namespace sensors
