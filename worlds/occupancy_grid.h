// A 2-D occupancy grid of a building's walls (and other colliding solids that reach above the
// floor: stairs up, obstacles, furniture proxies), the map that localisation matches against.
//
// Grid frame: cell (row, col) covers world x in [origin_x + col * res, origin_x + (col + 1) * res)
// and y in [origin_y + (rows - 1 - row) * res, ...): row 0 is the top (largest y), like the plan
// image. PNG: 0 = occupied, 255 = free (map_server convention). Metadata JSON: resolution_m,
// origin_m (world x, y of the lower-left corner of cell (rows-1, 0)), width, height, frame, png.
#pragma once

#include <filesystem>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "worlds/building.h"

namespace worlds {

struct OccupancyGridOptions {
  double resolution_m = 0.05;  // (0.005, 1]
  double margin_m = 0.5;       // free border around the walls' footprint, [0, 10]
  void Validate() const;
};

struct OccupancyGrid {
  double resolution_m = 0.0;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  cv::Mat cells;  // CV_8U, 0 occupied, 255 free
  // Cell of a world point (col, row); may lie outside the grid.
  Eigen::Vector2i CellOf(const Eigen::Vector2d& xy_m) const;
  bool OccupiedAt(const Eigen::Vector2d& xy_m) const;  // outside the grid counts as free
};

// Mesh furniture is loaded (assimp) for its bounding box: throws wf::InputError for a mesh assimp
// cannot read.
OccupancyGrid MakeOccupancyGrid(const BuildingModel& building, const OccupancyGridOptions& options = {});
// Writes `<stem>.png` and `<stem>.json` atomically (stem e.g. out/occupancy).
void WriteOccupancyGrid(const OccupancyGrid& grid, const std::filesystem::path& stem);

}  // namespace worlds
