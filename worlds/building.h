// The building model: the immutable, metric description of one floor that the MJCF writer, the
// occupancy grid and the mesh exporter all read.
//
// Frame: the plan's world frame (worlds/plan_truth.h): x right, y up the plan, z up, metres; the floor
// top is z = 0. Walls are vertical boxes standing on the floor, described by their centre line; door
// openings are gaps cut out of those boxes (full height: the MJCF has no lintels, so a walker, a
// capsule or a ray passes a door the way it would pass an open door).
//
// Two sources:
//  (a) a PlanTruth (generated plans): its wall segments, doors, rooms and landmarks, taken as exact;
//  (b) a real plan image plus a navigation-graph annotation file (../shared/data/floorplans_cmuq/
//      format) and a scale: walls are extracted from the image's pixels (axis-aligned walls only; see
//      building.cc), rooms and doors come from the annotation nodes, and every door node is snapped
//      to the gap the plan draws in the wall beside it (or, where none is drawn, cuts an opening).
//
// Extras that no plan shows (obstacles, furniture meshes, stairs, crosswalk patches) are given in
// BuildingOptions and placed as given. Nothing here touches MuJoCo; all functions are thread-safe.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "worlds/annotations.h"
#include "worlds/plan_truth.h"

namespace worlds {

// A wall box: centre line from p0 to p1 (metres), full thickness, standing from z = 0 to height.
struct WallBox {
  Eigen::Vector2d p0_m;
  Eigen::Vector2d p1_m;
  double thickness_m = 0.0;
  double Length() const { return (p1_m - p0_m).norm(); }
};

struct DoorPassage {
  std::string room;              // the room it serves; empty for corridor or exit doors
  Eigen::Vector2d centre_m;      // centre of the gap, on the wall's centre line
  Eigen::Vector2d along;         // unit vector along the wall
  Eigen::Vector2d to_corridor;   // unit normal pointing to the corridor side
  double width_m = 0.0;          // clear width of the gap
  double wall_thickness_m = 0.0;
  // Real plans: the door was snapped to the gap drawn in the wall (centre and width are the gap's);
  // false where the plan draws no gap near the door node and a door-wide passage was cleared.
  bool snapped_to_gap = false;
};

struct RoomInfo {
  std::string label;
  std::vector<Eigen::Vector2d> polygon_m;  // may be empty for annotated real plans
  Eigen::Vector2d label_m;                  // a point inside the room
};

// A sign plate on a wall face. The plate's face looks along `facing` (unit, horizontal).
struct SignPlate {
  std::string text;
  std::string kind;  // "door" or a landmark kind (EXIT, MEN, ...)
  Eigen::Vector3d centre_m;
  Eigen::Vector2d facing;
  double width_m = 0.30;
  double height_m = 0.20;
};

struct ObstacleSpec {
  enum class Shape { kBox, kCylinder, kMesh };
  Shape shape = Shape::kBox;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  // centre on the floor
  double yaw_rad = 0.0;
  // Box: half sizes x, y, z. Cylinder: radius, unused, half height. Mesh: ignored (its own extent).
  Eigen::Vector3d half_size_m{0.25, 0.25, 0.4};
  std::filesystem::path mesh_file;  // OBJ, PLY, glTF/GLB, STL (ASCII or binary), anything assimp reads
  double mesh_scale = 1.0;          // mesh units to metres
};

// A flight of stairs. `up`: steps rise from the floor towards `direction`. Down: a stairwell opening
// is cut in the floor and the steps descend into it towards `direction`.
struct StairsSpec {
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();  // centre of the first step's leading edge
  double yaw_rad = 0.0;                               // direction of travel, from +x about +z
  bool up = true;
  int steps = 8;
  double width_m = 1.2;
  double rise_m = 0.17;
  double run_m = 0.28;
};

// A zebra crossing painted on the floor: stripes across `yaw_rad`.
struct CrosswalkSpec {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;   // direction of travel across the stripes
  double length_m = 4.0;  // along the direction of travel
  double width_m = 2.0;   // stripe length
  double stripe_m = 0.5;  // stripe and gap width
};

struct BuildingOptions {
  double wall_height_m = 2.7;
  double default_wall_thickness_m = 0.15;  // real plans: walls thinner than this are thickened
  double door_width_m = 1.0;               // real plans: opening cut at each door node
  double door_search_radius_m = 0.6;       // real plans: a door node cuts walls this close
  double sign_height_m = 1.5;              // centre of a door sign above the floor
  // Real plans: walls are extracted at this minimum length; shorter dark runs are text or symbols.
  double min_wall_length_m = 0.95;
  std::vector<ObstacleSpec> obstacles;
  std::vector<StairsSpec> stairs;
  std::vector<CrosswalkSpec> crosswalks;
  // Throws wf::InputError naming the field, e.g. `building.wall_height_m = 0: must be in [1.5, 10]`.
  void Validate() const;
};

class BuildingModel {
 public:
  // (a) From a generated plan's truth (validated here). Wall segments are taken as plan_truth.h
  // defines them (already reaching through the walls they meet); an end lying on another wall's
  // centre line (a truth written with bare centre lines) is extended by half the thickness. Landmark
  // signs go beside the landmark's door when the truth names one. Throws wf::InputError on bad
  // truth/options.
  static BuildingModel FromTruth(const PlanTruth& truth, const BuildingOptions& options = {});
  // (b) From a real plan image and its navigation-graph annotations (pixels of that image; read
  // strictly, see worlds/annotations.h). Rooms are the room nodes; each door node serves the room the
  // graph's edges join it to (AssignDoors), and that room node orients the door.
  // Throws wf::InputError: not an image, empty or all-white image, annotation nodes outside the
  // image, scale not in (0, 1] m/px, malformed annotations.
  static BuildingModel FromPlanImage(const std::filesystem::path& image,
                                     const std::filesystem::path& annotations,
                                     double scale_m_per_px, const BuildingOptions& options = {});
  // The same with annotations already read (ReadPlanAnnotations); checks they lie inside the image.
  static BuildingModel FromPlanImage(const std::filesystem::path& image, const PlanAnnotations& annotations,
                                     double scale_m_per_px, const BuildingOptions& options = {});

  const std::vector<WallBox>& walls() const { return walls_; }
  const std::vector<DoorPassage>& doors() const { return doors_; }
  const std::vector<RoomInfo>& rooms() const { return rooms_; }
  const std::vector<SignPlate>& signs() const { return signs_; }
  // Free points the plan names (corridor graph nodes, annotated hallway nodes), metres.
  const std::vector<Eigen::Vector2d>& corridor_points_m() const { return corridor_points_m_; }
  const BuildingOptions& options() const { return options_; }
  // Axis-aligned footprint of the walls, metres (min, max).
  Eigen::Vector2d min_m() const { return min_m_; }
  Eigen::Vector2d max_m() const { return max_m_; }
  const std::string& source() const { return source_; }

 private:
  BuildingModel() = default;
  void Finish();  // computes the footprint and places signs

  std::vector<WallBox> walls_;
  std::vector<DoorPassage> doors_;
  std::vector<RoomInfo> rooms_;
  std::vector<SignPlate> signs_;
  std::vector<Eigen::Vector2d> corridor_points_m_;
  struct LandmarkAt {
    std::string text;
    Eigen::Vector2d xy_m;
    int door = -1;  // index into doors_: the sign goes beside that door, on its corridor side
  };
  std::vector<LandmarkAt> landmarks_m_;
  BuildingOptions options_;
  Eigen::Vector2d min_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_m_ = Eigen::Vector2d::Zero();
  std::string source_;
};

// Merges collinear wall boxes of equal thickness (within 1 mm and 0.5 degree) whose runs touch or
// overlap, so that a floor of 40 rooms stays at a few hundred boxes. Deterministic.
std::vector<WallBox> MergeCollinearWalls(std::vector<WallBox> walls);

// Cuts the gap [centre - width/2, centre + width/2] along `along` out of every wall parallel to it
// whose centre line passes within `max_offset_m` of `centre`.
std::vector<WallBox> CutOpening(const std::vector<WallBox>& walls, const Eigen::Vector2d& centre,
                                const Eigen::Vector2d& along, double width_m, double max_offset_m);

}  // namespace worlds

namespace worlds {

// One solid of the built world, in the world frame: what the MJCF writer emits as a geom, the mesh
// exporter as triangles and the occupancy grid as a footprint. Signs are not solids (see signs()).
struct Solid {
  enum class Shape { kBox, kCylinder, kMesh };
  enum class Role { kWall, kFloor, kCeiling, kStairs, kCrosswalk, kObstacle, kMeshVisual, kProxy };
  Shape shape = Shape::kBox;
  Role role = Role::kWall;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();  // cylinder: radius, radius, half height
  int mesh_index = -1;  // kMesh: index into BuildingOptions::obstacles
  bool collides = true;
  bool visible = true;
};

// All solids in a fixed order: walls, floor (a plane-sized box set; split around stairwells),
// ceiling (if `ceiling`), stairs, crosswalk stripes, obstacles (mesh obstacles as a non-colliding
// visual mesh plus an invisible box proxy for collision: MuJoCo collides meshes by their convex
// hull). `mesh_half_sizes` gives each mesh obstacle's bounding half sizes and centre offset
// (metres, after scaling) in obstacle order; entries for non-mesh obstacles are ignored.
struct MeshBounds {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();
};
std::vector<Solid> BuildingSolids(const BuildingModel& building, bool ceiling,
                                  const std::vector<MeshBounds>& mesh_bounds = {});
// The floor's axis-aligned holes (stairwell openings), metres: (min, max) corners.
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> FloorOpenings(const BuildingModel& building);

}  // namespace worlds
