#include "tests/sim_avatar/door_walks.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/error.h"
#include "sim/avatar.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"

namespace sim_test {
namespace {

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

}  // namespace

bool InsideWithClearance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p,
                         double clearance_m) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
    if (SegmentDistance(p, a, b) < clearance_m) return false;
  }
  return inside;
}

GeneratedBuilding MakeGeneratedBuilding(unsigned seed, const std::string& layout,
                                        const std::filesystem::path& dir, int max_rooms,
                                        double inside_m, double corridor_start_m) {
  worlds::PlanGeneratorOptions plan;
  plan.seed = seed;
  plan.layout = layout;
  plan.rooms = 10;
  GeneratedBuilding out;
  out.truth = worlds::GeneratePlan(plan).truth;
  const worlds::PlanTruth& t = out.truth;
  const worlds::BuildingModel building = worlds::BuildingModel::FromTruth(t);
  worlds::MjcfOptions mjcf;
  mjcf.texture_px = 64;
  mjcf.ceiling = false;
  mjcf.texture_seed = seed;
  const worlds::MjcfSummary written = worlds::WriteMjcfWorld(building, dir, mjcf);
  out.model = sim::LoadWorldWithAvatar(written.world_xml, sim::AvatarOptions{});

  // Rooms with a door of their own, spread over the floor (every k-th).
  std::vector<const worlds::Room*> rooms;
  for (const worlds::Room& r : t.rooms) {
    const worlds::Door* d = t.FindDoor(r.door_id);
    if (d && d->room == r.label && !r.polygon_px.empty()) rooms.push_back(&r);
  }
  const size_t step = std::max<size_t>(1, rooms.size() / std::max(1, max_rooms));
  int taken = 0;
  for (size_t k = 0; k < rooms.size() && taken < max_rooms; k += step) {
    const worlds::Room& room = *rooms[k];
    const worlds::Door& door = *t.FindDoor(room.door_id);
    const Eigen::Vector2d c = t.PixelToWorld(0.5 * (door.hinge_px + door.latch_px));
    const Eigen::Vector2d a = t.PixelToWorld(door.anchor_px);
    const Eigen::Vector2d in = (c - a).normalized();
    std::vector<Eigen::Vector2d> polygon;
    for (const auto& q : room.polygon_px) polygon.push_back(t.PixelToWorld(q));
    const Eigen::Vector2d target = c + inside_m * in;
    // The polygon runs along the walls' centre lines: 0.5 m clears the body and half a wall.
    if (!InsideWithClearance(polygon, target, 0.5)) continue;
    // The anchor's graph node and its foot on the corridor centre line.
    int anchor_id = -1;
    for (const worlds::GraphNode& n : t.graph_nodes) {
      if ((t.PixelToWorld(n.px) - a).norm() < 1e-6) anchor_id = n.id;
    }
    WF_DEMAND(anchor_id >= 0);
    int foot_id = -1;
    for (const worlds::GraphEdge& e : t.graph_edges) {
      if (e.a == anchor_id) foot_id = e.b;
      if (e.b == anchor_id) foot_id = e.a;
    }
    WF_DEMAND(foot_id >= 0);
    const Eigen::Vector2d foot = t.PixelToWorld(t.graph_nodes[foot_id].px);
    // A corridor neighbour of the foot (not a door's anchor) at least 1 m away.
    std::optional<Eigen::Vector2d> neighbour;
    for (const worlds::GraphEdge& e : t.graph_edges) {
      const int other = e.a == foot_id ? e.b : e.b == foot_id ? e.a : -1;
      if (other < 0) continue;
      const worlds::GraphNode& n = t.graph_nodes[other];
      if (n.kind == "anchor" || n.kind == "landmark") continue;
      const Eigen::Vector2d q = t.PixelToWorld(n.px);
      if ((q - foot).norm() >= 1.0 && !neighbour) neighbour = q;
    }
    if (!neighbour) continue;
    const Eigen::Vector2d along = (foot - *neighbour).normalized();  // walking toward the foot
    const double run = std::min(corridor_start_m, (foot - *neighbour).norm());
    const Eigen::Vector2d start = foot - run * along;
    ++taken;
    const double width = (t.PixelToWorld(door.latch_px) - t.PixelToWorld(door.hinge_px)).norm();
    DoorRoute from_anchor{room.label, {a, c, target}, 1, Heading(along), true, width, polygon};
    DoorRoute from_corridor{room.label, {start, foot, a, c, target}, 3, Heading(along), false,
                            width, polygon};
    // A foot closer than 5 cm to the anchor would be a duplicate route point.
    if ((foot - a).norm() < 0.05) from_corridor.points_m = {start, a, c, target}, from_corridor.door_point = 2;
    out.routes.push_back(std::move(from_anchor));
    out.routes.push_back(std::move(from_corridor));
  }
  return out;
}

}  // namespace sim_test
