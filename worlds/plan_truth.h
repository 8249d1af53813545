// The truth of a floor plan: what a generated plan image shows, exactly, in pixels and metres.
//
// Written beside every generated `plan.png` as `plan_truth.json`; read by the world builder (to make
// the MuJoCo building) and by `wayfinder plan eval` (to score the parser). Also the shape a real plan
// takes once its walls are extracted and its annotations read.
//
// Frames. Pixels: u right, v down, origin at the top-left pixel's centre, in the clean plan image.
// World (metres): x = u * scale_m_per_px, y = (image_height - 1 - v) * scale_m_per_px, z up; so the
// plan's top-left is at the world's upper left and a right-handed frame with z up results.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace worlds {

// A wall is the rectangle of length |p1 - p0| along its centre line and thickness_px across it, without
// end caps. Generated plans extend segments by half their thickness where they meet other walls, so the
// union of the rectangles is exactly the drawn wall ink; segments overlap at corners and junctions, and
// a door gap is the space between the end of one segment and the start of the next.
struct WallSegment {
  Eigen::Vector2d p0_px;  // centre line end points
  Eigen::Vector2d p1_px;
  double thickness_px = 0.0;
};

// Which hand the hinge is on, seen from the corridor looking into the room (for an exit door: looking
// out of the building). A double door records kLeft and its left hinge as hinge_px.
enum class SwingSide { kLeft, kRight };

// How the door opens: its leaf swings into the room (the usual case), into the corridor (as in many
// real plans), or it slides (elevators). JSON "opening": "into_room" | "into_corridor" | "sliding".
enum class DoorOpening { kIntoRoom, kIntoCorridor, kSliding };

struct Door {
  int id = 0;
  Eigen::Vector2d hinge_px;      // the hinge end of the gap
  Eigen::Vector2d latch_px;      // the other end of the gap (for a double door: the far hinge)
  double width_px = 0.0;         // |latch - hinge|
  SwingSide swing = SwingSide::kLeft;
  bool double_leaf = false;
  std::string room;              // label of the room it serves; empty for a corridor/exit door
  Eigen::Vector2d anchor_px;     // way point on the corridor side in front of the door
  DoorOpening opening = DoorOpening::kIntoRoom;  // optional in JSON (default into_room)
};

struct Room {
  std::string label;                     // "601", "1007"
  std::vector<Eigen::Vector2d> polygon_px;
  Eigen::Vector2d label_px;              // centre of the printed label
  int door_id = -1;                      // its door (Door::id), -1 if none
};

struct Landmark {
  std::string kind;   // EXIT, MEN, WOMEN, ELEVATOR, STAIRS
  std::string label;  // the printed text
  Eigen::Vector2d px; // centre of the printed label's ink
  int door_id = -1;   // the door into the landmark's space (the exit door for EXIT); optional in JSON
};

struct GraphNode {
  int id = 0;
  std::string kind;   // "hallway", "anchor", "junction", "corner", "landmark"
  std::string label;  // room label for an anchor, landmark label, or empty
  Eigen::Vector2d px;
};

struct GraphEdge {
  int a = 0;
  int b = 0;
  double length_px = 0.0;
};

struct PlanTruth {
  int image_width = 0;
  int image_height = 0;
  double scale_m_per_px = 0.0;
  std::string layout;      // double, L, T, loop; "real" for a real plan
  std::string wall_style;  // solid, double
  unsigned seed = 0;
  std::vector<WallSegment> walls;
  std::vector<Door> doors;
  std::vector<Room> rooms;
  std::vector<std::vector<Eigen::Vector2d>> corridors;  // polygons, pixels
  std::vector<GraphNode> graph_nodes;                   // corridor centre-line graph
  std::vector<GraphEdge> graph_edges;
  std::vector<Landmark> landmarks;
  // Snapshot mode: maps clean-plan pixels to snapshot pixels (homogeneous, row-major).
  std::optional<Eigen::Matrix3d> H_snapshot_plan;

  Eigen::Vector2d PixelToWorld(const Eigen::Vector2d& px) const;
  Eigen::Vector2d WorldToPixel(const Eigen::Vector2d& xy_m) const;
  const Room* FindRoom(const std::string& label) const;
  const Door* FindDoor(int id) const;
  // Throws wf::InputError naming the field when the truth is inconsistent (unknown door ids, rooms
  // without polygons, non-positive scale).
  void Validate(const std::string& what = "plan_truth") const;
};

// JSON with both pixel and metre coordinates (metres are written for readers; pixels are read back).
// Writing is atomic; reading is strict (unknown keys are errors) and names the file and field.
void WritePlanTruth(const std::filesystem::path& path, const PlanTruth& truth);
PlanTruth ReadPlanTruth(const std::filesystem::path& path);
std::string PlanTruthToJson(const PlanTruth& truth);
PlanTruth PlanTruthFromJson(const std::string& json, const std::string& source_name);

}  // namespace worlds
