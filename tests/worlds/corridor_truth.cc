#include "tests/worlds/corridor_truth.h"

namespace wftest {

worlds::PlanTruth CorridorTruth() {
  worlds::PlanTruth t;
  t.scale_m_per_px = 0.02;
  t.image_width = 700;
  t.image_height = 600;
  t.layout = "double";
  t.wall_style = "solid";
  t.seed = 1;
  const auto px = [&](double x, double y) { return t.WorldToPixel({x, y}); };
  const double th = kWallThicknessM / t.scale_m_per_px;
  const auto wall = [&](double x0, double y0, double x1, double y1) {
    t.walls.push_back({px(x0, y0), px(x1, y1), th});
  };
  wall(0, 4, 12, 4);
  wall(0, 7, 12, 7);
  wall(0, 0, 12, 0);
  wall(0, 11, 12, 11);
  wall(0, 0, 0, 11);
  wall(12, 0, 12, 11);
  for (double x : {4.0, 8.0}) {
    wall(x, 0, x, 4);
    wall(x, 7, x, 11);
  }
  int id = 0;
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < 3; ++i) {
      const double x = kDoorX[i], y = side == 0 ? 4.0 : 7.0;
      const std::string label = std::to_string(601 + side * 3 + i);
      worlds::Door d;
      d.id = id++;
      d.hinge_px = px(x - kDoorWidthM / 2, y);
      d.latch_px = px(x + kDoorWidthM / 2, y);
      d.width_px = kDoorWidthM / t.scale_m_per_px;
      d.room = label;
      d.anchor_px = px(x, kCorridorY);
      t.doors.push_back(d);
      worlds::Room r;
      r.label = label;
      const double x0 = 4.0 * i, y0 = side == 0 ? 0.0 : 7.0;
      r.polygon_px = {px(x0, y0), px(x0 + 4, y0), px(x0 + 4, y0 + 4), px(x0, y0 + 4)};
      r.label_px = px(x0 + 2, y0 + 2);
      r.door_id = d.id;
      t.rooms.push_back(r);
    }
  }
  t.corridors.push_back({px(0, 4), px(12, 4), px(12, 7), px(0, 7)});
  for (int i = 0; i <= 22; ++i) {
    worlds::GraphNode n;
    n.id = i;
    n.kind = "hallway";
    n.px = px(0.5 + 0.5 * i, kCorridorY);
    t.graph_nodes.push_back(n);
    if (i > 0) t.graph_edges.push_back({i - 1, i, 0.5 / t.scale_m_per_px});
  }
  t.landmarks.push_back({"EXIT", "EXIT", px(11.8, kCorridorY)});
  t.Validate();
  return t;
}

}  // namespace wftest
