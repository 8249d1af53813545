// Internal to the floor-plan generator: the building's geometry before it is drawn.
//
// A layout is a set of axis-aligned boxes on the clean plan's pixel grid (integer centre-line
// coordinates): closed spaces (numbered rooms, stairs, elevator, restrooms), open spaces (corridor legs
// and exit vestibules), the doors between them, and the corridor centre-line segments. The truth's walls
// and graph are derived from it; the drawing code renders it.
#pragma once

#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "worlds/plan_truth.h"

namespace worlds {
struct PlanGeneratorOptions;
}

namespace worlds::plan_internal {

struct Box {  // x0 < x1, y0 < y1; edges are wall centre lines
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Contains(const Eigen::Vector2d& p) const { return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1; }
  Eigen::Vector2d Centre() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
};

// kBlank: a closed space with no door (the two sides of a blank corridor stretch).
enum class SpaceKind { kRoom, kStairs, kElevator, kMen, kWomen, kVestibule, kBlank };

const char* LandmarkName(SpaceKind kind);  // "STAIRS", ...; nullptr for rooms and vestibules

struct Space {
  SpaceKind kind = SpaceKind::kRoom;
  Box box;
  std::string label;  // room number; empty otherwise
  int door = -1;      // index into Layout::doors (for a vestibule: its exit door); -1 for kBlank
};

struct DoorSpec {
  Eigen::Vector2i hinge;  // on the wall centre line
  Eigen::Vector2i latch;
  Eigen::Vector2i into;   // unit axis vector from the corridor side into the space (out of the building)
  bool double_leaf = false;
  DoorOpening opening = DoorOpening::kIntoRoom;
  int space = -1;         // the space it leads into; -1 for an exit at a corridor end
  bool exit = false;
  int segment = -1;       // centre-line segment its anchor attaches to; -1: the nearest one
  int thickness_px = 0;   // of the wall it sits in
};

struct KeyNode {
  Eigen::Vector2d px;
  std::string kind;  // hallway (corridor end), corner, junction
};

struct Layout {
  int width = 0, height = 0;  // image size
  double scale_m_per_px = 0.05;
  int interior_px = 3, exterior_px = 7;  // wall thickness (odd)
  std::vector<Space> spaces;
  std::vector<Box> corridors;  // legs, then vestibules
  std::vector<DoorSpec> doors;
  std::vector<KeyNode> key_nodes;
  std::vector<std::pair<int, int>> segments;  // centre-line segments between key nodes
};

// Builds a random layout with exactly options.rooms numbered rooms, transformed into image pixels
// (a random one of the 8 axis-aligned orientations) with a margin around the building.
Layout MakeLayout(const PlanGeneratorOptions& options, std::mt19937& rng);

// Walls split at door gaps, with the thickness rules of plan_truth.h's WallSegment.
std::vector<WallSegment> ComputeWalls(const Layout& layout);

// Doors (ids = index), rooms (label positions left at the box centre), corridors, graph, in truth form.
// Landmarks are added by the drawing code, which knows where their labels landed.
void FillTruthGeometry(const Layout& layout, PlanTruth& truth);

}  // namespace worlds::plan_internal
