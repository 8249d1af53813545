#include "navstack/obstacle_perception.h"

#include <cmath>
#include <algorithm>
#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace navstack {

void ObstaclePerceptionOptions::Validate() const {
  auto fail = [](const std::string& field, double v, const char* want) {
    throw wf::InputError("obstacle_perception." + field + " = " + std::to_string(v) + ": must be " + want);
  };
  if (!(min_height_m >= 0 && min_height_m < max_height_m)) fail("min_height_m", min_height_m, "in [0, max_height_m)");
  if (!(max_range_m > 0 && max_range_m <= 20)) fail("max_range_m", max_range_m, "in (0, 20]");
  if (!(cell_m > 0.01 && cell_m <= 1)) fail("cell_m", cell_m, "in (0.01, 1]");
  if (min_points_per_cell < 1) fail("min_points_per_cell", min_points_per_cell, ">= 1");
  if (pixel_stride < 1 || pixel_stride > 32) fail("pixel_stride", pixel_stride, "in [1, 32]");
  if (!(max_piece_m > 0 && max_piece_m <= 5)) fail("max_piece_m", max_piece_m, "in (0, 5]");
}

ObstaclePerception::ObstaclePerception(const ObstaclePerceptionOptions& options) : options_(options) {
  options_.Validate();
}

std::vector<PerceivedObstacle> ObstaclePerception::Perceive(const sensors::RgbdFrame& frame,
                                                            const Eigen::Isometry3d& T_world_camera,
                                                            const Eigen::Vector2d& body_xy_m,
                                                            double body_heading_rad) const {
  if (frame.depth_m.empty() || frame.depth_m.type() != CV_32FC1) {
    throw wf::InputError("obstacle perception: frame has no CV_32FC1 depth image");
  }
  const ObstaclePerceptionOptions& o = options_;
  // Body-frame grid: x forward [0, range], y left [-range, range].
  const int nx = static_cast<int>(std::ceil(o.max_range_m / o.cell_m));
  const int ny = 2 * nx;
  cv::Mat counts = cv::Mat::zeros(ny, nx, CV_32S);
  const double c = std::cos(body_heading_rad), s = std::sin(body_heading_rad);
  const sensors::CameraIntrinsics& K = frame.intrinsics;
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d t = T_world_camera.translation();
  for (int v = 0; v < frame.depth_m.rows; v += o.pixel_stride) {
    const float* row = frame.depth_m.ptr<float>(v);
    for (int u = 0; u < frame.depth_m.cols; u += o.pixel_stride) {
      const double d = row[u];
      if (d <= 0) continue;
      const Eigen::Vector3d p_c((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
      const Eigen::Vector3d p_w = R * p_c + t;
      if (p_w.z() < o.min_height_m || p_w.z() > o.max_height_m) continue;
      const double dx = p_w.x() - body_xy_m.x(), dy = p_w.y() - body_xy_m.y();
      const double bx = c * dx + s * dy, by = -s * dx + c * dy;
      if (bx < 0 || bx >= o.max_range_m || std::abs(by) >= o.max_range_m) continue;
      const int ix = static_cast<int>(bx / o.cell_m), iy = static_cast<int>((by + o.max_range_m) / o.cell_m);
      if (ix < nx && iy >= 0 && iy < ny) ++counts.at<int>(iy, ix);
    }
  }
  cv::Mat occupied = counts >= o.min_points_per_cell;
  cv::Mat labels;
  const int n = cv::connectedComponents(occupied, labels, 8, CV_32S);
  // Each component is split into pieces on a coarse grid of max_piece_m; each piece is one circle
  // around its cells' centroid.
  const int piece = std::max(1, static_cast<int>(std::round(o.max_piece_m / o.cell_m)));
  struct Acc { double sx = 0, sy = 0; int cells = 0, points = 0; std::vector<Eigen::Vector2d> pts; };
  std::map<std::tuple<int, int, int>, Acc> pieces;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const int l = labels.at<int>(iy, ix);
      if (l == 0) continue;
      Acc& a = pieces[{l, iy / piece, ix / piece}];
      const Eigen::Vector2d b((ix + 0.5) * o.cell_m, (iy + 0.5) * o.cell_m - o.max_range_m);
      a.sx += b.x(); a.sy += b.y(); ++a.cells; a.points += counts.at<int>(iy, ix); a.pts.push_back(b);
    }
  }
  // Extent of each component (cells), to tell walls from objects.
  std::vector<int> x0(n, 1 << 30), x1(n, -1), y0(n, 1 << 30), y1(n, -1);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const int l = labels.at<int>(iy, ix);
      if (l == 0) continue;
      x0[l] = std::min(x0[l], ix); x1[l] = std::max(x1[l], ix);
      y0[l] = std::min(y0[l], iy); y1[l] = std::max(y1[l], iy);
    }
  }
  std::vector<PerceivedObstacle> out;
  out.reserve(pieces.size());
  for (const auto& [key, a] : pieces) {
    const Eigen::Vector2d centre_b(a.sx / a.cells, a.sy / a.cells);
    double r = 0;
    for (const Eigen::Vector2d& p : a.pts) r = std::max(r, (p - centre_b).norm());
    r += 0.5 * o.cell_m;
    PerceivedObstacle ob;
    ob.circle.position_m = body_xy_m + Eigen::Vector2d(c * centre_b.x() - s * centre_b.y(),
                                                       s * centre_b.x() + c * centre_b.y());
    ob.circle.radius_m = r;
    ob.bearing_rad = std::atan2(centre_b.y(), centre_b.x());
    ob.distance_m = std::max(0.0, centre_b.norm() - r);
    ob.points = a.points;
    const int l = std::get<0>(key);
    ob.component_extent_m = (std::max(x1[l] - x0[l], y1[l] - y0[l]) + 1) * o.cell_m;
    out.push_back(ob);
  }
  return out;
}

}  // namespace navstack
