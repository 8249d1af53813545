// The navigation-graph annotations of a real floor plan, in the CMU-Q data set's format
// (../shared/data/floorplans_cmuq/*.json), read strictly, and what the graph says about rooms and doors.
//
// Format (pixels of the plan image: u right, v down):
//   {"nodes": [{"id": int, "name": str, "x": px, "y": px}, ...],
//    "edges": [{"id_1": int, "id_2": int}, ...],
//    "scale": [number, number]}            // optional
// Reading rules (each failure is a wf::InputError "<file>: <JSON path>: <what was expected>", e.g.
// "CS-Corridor.json: edges[3].id_2: 999: no node with this id"):
//  - no key outside those above; every field present with its type; ids fit an int;
//  - `nodes` is not empty; names are not empty; x, y are finite;
//  - a node id is used once, except that a node repeated verbatim (same id, name, x and y: the shipped
//    graphs do this) is kept once and counted in `repeated_nodes`;
//  - every edge joins two distinct existing nodes; an edge repeated (either order) is kept once and
//    counted in `repeated_edges`;
//  - `scale`, when present, is a list of two positive finite numbers, as every shipped file has it
//    ([0.7717..., 1] in CS-Corridor.json). The data set does not document what it means (not metres per
//    pixel: 0.77 m/px would make the 1275 px wide CS plan 980 m wide), so it is carried and reported but
//    never used: the metric scale of a real plan is always given explicitly (--scale-m-per-px).
// Whether the nodes lie inside the image is checked separately (CheckInsideImage), by the caller that
// has read the image.
//
// Node kinds follow the data set's naming: a name containing "_door" is a door ("1001_door",
// "1002_door_2", "entrance_door"); a name of digits and capitals starting with a digit is a room
// ("1001", "1010A"); anything else is a hallway point ("hallway", "stairs", "walkway").
//
// All functions are pure and thread-safe.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace worlds {

enum class AnnotationKind { kRoom, kDoor, kHallway };

struct AnnotationNode {
  int id = 0;
  std::string name;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  AnnotationKind kind = AnnotationKind::kHallway;
  int json_index = 0;  // its position in the file's `nodes` list, for messages
};

struct PlanAnnotations {
  std::string source;                      // the file, as messages name it
  std::vector<AnnotationNode> nodes;       // file order, verbatim repeats dropped; ids unique
  std::vector<std::pair<int, int>> edges;  // indices into `nodes`, file order, repeats dropped
  std::vector<std::vector<int>> neighbours;  // per node: indices of the nodes an edge joins it to
  std::optional<Eigen::Vector2d> scale;    // the file's own `scale`, meaning undocumented (see above)
  int repeated_nodes = 0;
  int repeated_edges = 0;

  // Throws wf::InputError naming nodes[i] when a node lies outside [0, width-1] x [0, height-1] px:
  // "<file>: nodes[4] ("601") at (10, 9000) px lies outside the 400x300 image".
  void CheckInsideImage(int width, int height) const;
  // Index of the node with `id`, or -1.
  int Find(int id) const;
};

// `text` is the file's content; `source` names it in messages. Throws wf::InputError (see above).
PlanAnnotations ParsePlanAnnotations(const std::string& text, const std::string& source);
// Reads and parses `path`; messages name path.string().
PlanAnnotations ReadPlanAnnotations(const std::filesystem::path& path);

AnnotationKind AnnotationKindOf(const std::string& name);

// The room a door node serves, as the graph says it. The edges decide: the room node joined to the
// door by an edge; where several are, the one the door's name names ("1055_door_1" -> "1055"), else the
// nearest. Only a door joined to no room node falls back to its name's prefix, when that is a room name
// ("1002_door_1" -> "1002"; "entrance_door" serves no room). The shipped graphs need this order: in
// CS-Corridor.json a second node named "1016_door" is joined to, and drawn beside, room 1005.
struct DoorAssignment {
  int door = -1;       // index into nodes
  int room_node = -1;  // index into nodes, or -1 when no room node is joined to the door
  std::string room;    // the room's label; empty when the door serves no room
  enum class By { kEdge, kName, kNone } by = By::kNone;
  bool name_disagrees = false;  // by edge, and the name's own prefix is a different room label
};
std::vector<DoorAssignment> AssignDoors(const PlanAnnotations& annotations);

// One line for the command line: nodes by kind, edges, repeats dropped, nodes joined to nothing, doors
// placed by an edge or by name, the file's scale. E.g. "annotations CS-Corridor.json: 58 nodes (25
// doors, 22 rooms, 11 hallway; 2 repeated verbatim, dropped), 54 edges, 2 nodes without edges; doors:
// 20 by edge (1 unlike its name), 3 by name, 2 serving no room; scale [0.7717287488, 1] (meaning
// undocumented, not used)".
std::string AnnotationsSummary(const PlanAnnotations& annotations);

}  // namespace worlds
