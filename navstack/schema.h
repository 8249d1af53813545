// The semantic schema of a floor plan: rooms, their doors and entry points, landmarks, and the hallway
// graph that connects them. Produced by `ParsePlan` (plan_parser.h), saved as schema.json, read back by
// routing (route.h). Immutable after construction: build it with `Schema::Build`, query it const.
//
// Frames and units: pixels of the parsed (original) plan image, u right, v down, origin at the top-left
// pixel's centre. `scale_m_per_px` converts to metres when known (0 when unknown).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace navstack {

struct SchemaRoom {
  std::string label;                       // "1013"
  Eigen::Vector2d label_px{0, 0};          // centre of the printed number
  std::optional<Eigen::Vector2d> door_px;  // centre of the door's gap in the wall
  std::optional<Eigen::Vector2d> entry_px; // anchor on the hallway in front of the door
};

struct SchemaLandmark {
  std::string kind;   // canonical word: EXIT, MEN, WOMEN, ELEVATOR, STAIRS, HALLWAY, HALL, ...
  std::string label;  // the text as printed (read)
  Eigen::Vector2d px{0, 0};
};

enum class NodeKind { kRoom, kDoor, kHallway, kLandmark };
const char* NodeKindName(NodeKind kind);

struct SchemaNode {
  int id = 0;  // == index in Schema::nodes()
  NodeKind kind = NodeKind::kHallway;
  std::string label;  // room label (room, door, and the entry hallway node), landmark label, or empty
  Eigen::Vector2d px{0, 0};
};

struct SchemaEdge {
  int a = 0;
  int b = 0;
  double length_px = 0.0;
};

class Schema {
 public:
  struct Parts {
    int image_width = 0;
    int image_height = 0;
    double scale_m_per_px = 0.0;  // 0 = unknown
    std::vector<SchemaRoom> rooms;
    std::vector<SchemaLandmark> landmarks;
    std::vector<SchemaNode> nodes;
    std::vector<SchemaEdge> edges;
  };
  Schema() = default;
  // Checks the parts (ids == indices, edges name existing nodes, non-negative lengths, unique room
  // labels, positive image size) and throws wf::InputError naming `source` and the field otherwise.
  static Schema Build(Parts parts, const std::string& source = "schema");

  int image_width() const { return p_.image_width; }
  int image_height() const { return p_.image_height; }
  std::optional<double> scale_m_per_px() const {
    return p_.scale_m_per_px > 0 ? std::optional<double>(p_.scale_m_per_px) : std::nullopt;
  }
  const std::vector<SchemaRoom>& rooms() const { return p_.rooms; }
  const std::vector<SchemaLandmark>& landmarks() const { return p_.landmarks; }
  const std::vector<SchemaNode>& nodes() const { return p_.nodes; }
  const std::vector<SchemaEdge>& edges() const { return p_.edges; }

  // (1) where is room X; (2) its door and anchor are in the returned room. Null when unknown.
  const SchemaRoom* FindRoom(const std::string& label) const;
  // The graph node a label names: the room node of that label, else a landmark node with that label
  // (case-insensitive), else -1.
  int FindNode(const std::string& label) const;
  // Every node a label names: the room node, else all the landmark nodes with that label
  // (case-insensitive; a plan prints EXIT at each exit), in id order; empty when none.
  std::vector<int> FindNodes(const std::string& label) const;
  // (3) neighbouring way points: the nodes adjacent to `node_id`, with the edge length.
  std::vector<std::pair<int, double>> Neighbours(int node_id) const;
  // Known labels (rooms and landmarks) closest to `label` by edit distance, best first, at most `count`.
  std::vector<std::string> ClosestLabels(const std::string& label, int count = 3) const;

 private:
  Parts p_;
  std::vector<std::vector<std::pair<int, double>>> adjacency_;
};

// JSON I/O. Writing is atomic. Reading is strict (unknown or missing keys are errors) and throws
// wf::InputError as one line naming the file and the field.
std::string SchemaToJson(const Schema& schema);
Schema SchemaFromJson(const std::string& json, const std::string& source_name);
void WriteSchema(const std::filesystem::path& path, const Schema& schema);
Schema ReadSchema(const std::filesystem::path& path);

// Levenshtein distance, case-insensitive.
int EditDistance(const std::string& a, const std::string& b);

}  // namespace navstack
