// Door walks in generated buildings: for a generated plan (worlds::GeneratePlan), its MuJoCo world
// with the avatar, and per room a route from the corridor through the room's door to a point inside.
//
// Routes come from the plan's truth: the door's gap centre C (hinge/latch midpoint), its anchor A
// (0.7 m into the corridor on the door's normal), the anchor's foot F on the corridor centre line
// (its graph neighbour), and the target T = C + inside_m along the normal into the room (checked to
// lie inside the room polygon with clearance). Two starts: standing at the anchor facing along the
// corridor, and walking from a corridor point `corridor_start_m` before the foot.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/mujoco_model.h"
#include "worlds/plan_truth.h"

namespace sim_test {

struct DoorRoute {
  std::string room;
  std::vector<Eigen::Vector2d> points_m;  // start ... anchor, gap centre, target
  int door_point = -1;                    // index of the gap centre in points_m
  double start_heading_rad = 0.0;
  bool from_anchor = false;
  double door_width_m = 0.0;
  std::vector<Eigen::Vector2d> room_polygon_m;
};

struct GeneratedBuilding {
  worlds::PlanTruth truth;
  sim::MjModelPtr model;  // the world with the default avatar
  std::vector<DoorRoute> routes;
};

// Generates the plan (seed, layout, 10 rooms), writes its world under `dir` and loads it with the
// avatar; routes for up to `max_rooms` rooms spread over the floor, two starts each.
GeneratedBuilding MakeGeneratedBuilding(unsigned seed, const std::string& layout,
                                        const std::filesystem::path& dir, int max_rooms,
                                        double inside_m = 1.5, double corridor_start_m = 3.0);

// Whether `p` is inside `polygon` with at least `clearance_m` to every edge.
bool InsideWithClearance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p,
                         double clearance_m);

}  // namespace sim_test
