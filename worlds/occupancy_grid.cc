#include "worlds/occupancy_grid.h"

#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "worlds/mesh_export.h"

namespace worlds {

void OccupancyGridOptions::Validate() const {
  if (!(resolution_m > 0.005 && resolution_m <= 1.0)) {
    throw wf::InputError("occupancy.resolution_m = " + std::to_string(resolution_m) + ": must be in (0.005, 1]");
  }
  if (!(margin_m >= 0.0 && margin_m <= 10.0)) {
    throw wf::InputError("occupancy.margin_m = " + std::to_string(margin_m) + ": must be in [0, 10]");
  }
}

Eigen::Vector2i OccupancyGrid::CellOf(const Eigen::Vector2d& xy) const {
  const int col = static_cast<int>(std::floor((xy.x() - origin_m.x()) / resolution_m));
  const int from_bottom = static_cast<int>(std::floor((xy.y() - origin_m.y()) / resolution_m));
  return {col, cells.rows - 1 - from_bottom};
}

bool OccupancyGrid::OccupiedAt(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2i c = CellOf(xy);
  if (c.x() < 0 || c.y() < 0 || c.x() >= cells.cols || c.y() >= cells.rows) return false;
  return cells.at<uchar>(c.y(), c.x()) == 0;
}

OccupancyGrid MakeOccupancyGrid(const BuildingModel& building, const OccupancyGridOptions& options) {
  options.Validate();
  OccupancyGrid g;
  g.resolution_m = options.resolution_m;
  const Eigen::Vector2d lo = building.min_m() - Eigen::Vector2d::Constant(options.margin_m);
  const Eigen::Vector2d hi = building.max_m() + Eigen::Vector2d::Constant(options.margin_m);
  g.origin_m = lo;
  const int cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / g.resolution_m));
  const int rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / g.resolution_m));
  if (static_cast<double>(cols) * rows > 2e8) {
    throw wf::InputError("occupancy.resolution_m = " + std::to_string(g.resolution_m) +
                         ": grid of " + std::to_string(cols) + "x" + std::to_string(rows) + " cells is too large");
  }
  g.cells = cv::Mat(rows, cols, CV_8U, cv::Scalar(255));
  // Sub-pixel polygon fill (4 fractional bits) of each solid's footprint.
  constexpr int kShift = 4;
  const auto to_px = [&](const Eigen::Vector2d& p) {
    const double u = (p.x() - lo.x()) / g.resolution_m, v = rows - (p.y() - lo.y()) / g.resolution_m;
    return cv::Point(static_cast<int>(std::lround(u * 16)), static_cast<int>(std::lround(v * 16)));
  };
  // Mesh furniture covers its loaded mesh's bounding box (what its collision proxy is), not the
  // spec's half sizes, which meshes ignore.
  std::vector<MeshBounds> bounds;
  for (const ObstacleSpec& o : building.options().obstacles) {
    const Eigen::Vector3d half = o.shape == ObstacleSpec::Shape::kMesh
                                     ? MeshHalfSize(LoadMeshFile(o.mesh_file, o.mesh_scale))
                                     : o.half_size_m;
    bounds.push_back({Eigen::Vector3d::Zero(), half});
  }
  for (const Solid& s : BuildingSolids(building, false, bounds)) {
    if (!s.collides || s.role == Solid::Role::kFloor || s.centre_m.z() + s.half_size_m.z() < 0.05) continue;
    std::vector<cv::Point> poly;
    if (s.shape == Solid::Shape::kCylinder) {
      for (int i = 0; i < 24; ++i) {
        const double a = 2 * M_PI * i / 24;
        poly.push_back(to_px(s.centre_m.head<2>() + s.half_size_m.x() * Eigen::Vector2d(std::cos(a), std::sin(a))));
      }
    } else {
      const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
      for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const double x = a * s.half_size_m.x(), y = b * s.half_size_m.y();
        poly.push_back(to_px(s.centre_m.head<2>() + Eigen::Vector2d(c * x - sn * y, sn * x + c * y)));
      }
    }
    cv::fillConvexPoly(g.cells, poly, cv::Scalar(0), cv::LINE_8, kShift);
  }
  return g;
}

void WriteOccupancyGrid(const OccupancyGrid& grid, const std::filesystem::path& stem) {
  std::vector<unsigned char> png;
  cv::imencode(".png", grid.cells, png, {cv::IMWRITE_PNG_COMPRESSION, 6});
  const std::filesystem::path png_path = stem.string() + ".png";
  wf::WriteFileAtomically(png_path, png);
  const nlohmann::json meta = {
      {"resolution_m", grid.resolution_m},
      {"origin_m", {grid.origin_m.x(), grid.origin_m.y()}},
      {"width", grid.cells.cols},
      {"height", grid.cells.rows},
      {"frame", "world (x right, y up, metres); row 0 = largest y; origin = lower-left corner"},
      {"occupied_value", 0},
      {"free_value", 255},
      {"png", png_path.filename().string()},
  };
  wf::WriteFileAtomically(stem.string() + ".json", meta.dump(2) + "\n");
}

}  // namespace worlds
