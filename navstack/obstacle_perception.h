// Obstacles from one depth frame: unproject, drop floor and ceiling points by their height above the
// floor (from the camera pose), bin the rest into a 2-D grid in the body frame and take connected
// components as obstacles. Large components (walls) are split into pieces no wider than
// `max_piece_m`, so that every obstacle is a small circle the Fajen-Warren model can use.
//
// Frames: the camera pose T_world_camera is an OpenCV camera frame in the world (z up world, floor at
// z = 0). Obstacles are returned in the world plane and with bearing (radians, body frame, positive to
// the left) and distance (metres, walker centre to the circle's edge) from the given body pose.
// Pure computation; thread-safe (const).
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "navstack/fajen_warren.h"
#include "sensors/rgbd_frame.h"

namespace navstack {

struct ObstaclePerceptionOptions {
  double min_height_m = 0.10;   // points lower are floor
  double max_height_m = 1.90;   // points higher are ceiling / overhead
  double max_range_m = 5.0;     // (0, 20]: points further away are ignored
  double cell_m = 0.10;         // (0.01, 1]: grid cell size
  int min_points_per_cell = 3;  // >= 1
  int pixel_stride = 4;         // [1, 32]: every n-th pixel in u and v
  double max_piece_m = 0.5;     // (0, 5]: components are split into pieces this wide
  void Validate() const;        // throws wf::InputError naming the field
};

struct PerceivedObstacle {
  Obstacle circle;          // world plane
  double bearing_rad = 0.0;   // body frame, positive left
  double distance_m = 0.0;    // body centre to the circle's edge, >= 0
  int points = 0;
  double component_extent_m = 0.0;  // largest side of its connected component's box (walls: long)
};

class ObstaclePerception {
 public:
  explicit ObstaclePerception(const ObstaclePerceptionOptions& options = {});
  // `body_xy_m` / `body_heading_rad`: where the walker's centre is (the estimate). Throws
  // wf::InputError when the frame has no depth image.
  std::vector<PerceivedObstacle> Perceive(const sensors::RgbdFrame& frame,
                                          const Eigen::Isometry3d& T_world_camera,
                                          const Eigen::Vector2d& body_xy_m, double body_heading_rad) const;
  const ObstaclePerceptionOptions& options() const { return options_; }

 private:
  ObstaclePerceptionOptions options_;
};

}  // namespace navstack
