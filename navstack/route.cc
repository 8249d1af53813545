#include "navstack/route.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <set>

#include "common/error.h"

namespace navstack {
namespace {

std::string Suggest(const Schema& s, const std::string& label) {
  std::string out;
  for (const std::string& c : s.ClosestLabels(label, 3)) out += (out.empty() ? "" : ", ") + c;
  return out.empty() ? "the schema has no labels" : "closest known: " + out;
}

std::string Distance(const Route& r, double px) {
  char buf[64];
  if (auto m = r.Metres(px)) std::snprintf(buf, sizeof buf, "%.1f m", *m);
  else std::snprintf(buf, sizeof buf, "%.0f px", px);
  return buf;
}

}  // namespace

void RouteOptions::Validate() const {
  if (!(turn_baseline_px >= 0.0)) {
    throw wf::InputError("route.turn_baseline_px = " + std::to_string(turn_baseline_px) + ": must be >= 0");
  }
  if (!(end_margin_px >= 0.0)) {
    throw wf::InputError("route.end_margin_px = " + std::to_string(end_margin_px) + ": must be >= 0");
  }
  if (!(turn_threshold_deg > 0.0 && turn_threshold_deg < 180.0)) {
    throw wf::InputError("route.turn_threshold_deg = " + std::to_string(turn_threshold_deg) +
                         ": must be in (0, 180)");
  }
}

namespace {

// Side way points searched for doors hanging off a path node, and how far a door hangs (in its own
// door-to-entry legs, about 0.7 m each: the corridor's half width and the spur into the door's recess).
constexpr int kMaxSideHops = 16;
constexpr double kDoorReach = 3.0;

/* Dijkstra from the start node a to b; the path is then walked once to pick the instant goals (doors,
 * turns of more than the threshold, the destination) and the landmarks whose nodes hang off the path.
 * `from` names the start in messages. */
Route RouteBetween(const Schema& s, int a, int b, const std::string& from, const std::string& to,
                   const RouteOptions& options) {
  Route r;
  r.scale_m_per_px = s.scale_m_per_px();
  const int n = static_cast<int>(s.nodes().size());
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[a] = 0.0;
  open.push({0.0, a});
  while (!open.empty()) {
    auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (u == b) break;
    // Landmark and room nodes are ends, not through-ways (a route does not cut through a room).
    if (u != a && (s.nodes()[u].kind == NodeKind::kRoom || s.nodes()[u].kind == NodeKind::kLandmark)) {
      continue;
    }
    for (auto [v, w] : s.Neighbours(u)) {
      if (d + w < dist[v]) {
        dist[v] = d + w;
        prev[v] = u;
        open.push({dist[v], v});
      }
    }
  }
  if (!std::isfinite(dist[b])) {
    r.status = RouteStatus::kNoRoute;
    r.message = "no route from \"" + from + "\" to \"" + to + "\": they are not connected in the plan";
    return r;
  }
  for (int v = b; v >= 0; v = prev[v]) r.node_path.insert(r.node_path.begin(), v);
  r.status = RouteStatus::kOk;
  r.length_px = dist[b];

  const auto& nodes = s.nodes();
  const std::set<int> on_path(r.node_path.begin(), r.node_path.end());
  std::set<int> reported;
  std::set<std::string> reported_rooms;
  std::vector<std::pair<PassedLandmark, int>> hanging;  // landmarks off the path, and their nodes
  double last_goal_along = 0.0;
  auto add_goal = [&](int id, const std::string& what) {
    InstantGoal g;
    g.node_id = id;
    g.kind = nodes[id].kind;
    g.label = nodes[id].label;
    g.what = what;
    g.px = nodes[id].px;
    g.along_px = dist[id];
    g.leg_px = dist[id] - last_goal_along;
    last_goal_along = dist[id];
    r.goals.push_back(g);
  };
  const std::string& from_label = nodes[a].label;
  const std::string& to_label = nodes[b].label;
  for (size_t i = 0; i < r.node_path.size(); ++i) {
    const int id = r.node_path[i];
    const SchemaNode& node = nodes[id];
    if (i == 0) continue;
    if (i + 1 == r.node_path.size()) {
      add_goal(id, "arrive at " + to_label);
      break;
    }
    if (node.kind == NodeKind::kDoor) {
      if (node.label == from_label) add_goal(id, "leave " + from_label + " through its door");
      else if (node.label == to_label) add_goal(id, "door of " + to_label);
      else r.landmarks.push_back({"door", node.label, dist[id]});
    } else if (node.kind == NodeKind::kHallway) {
      // Directions over a baseline on each side, so that the skeleton's small zig-zags (around door
      // swings, a few pixels each) are not turns; and no second turn within a baseline of the last.
      auto reach = [&](int step) {
        size_t k = i;
        while (true) {
          const size_t next = step < 0 ? (k == 0 ? k : k - 1) : std::min(k + 1, r.node_path.size() - 1);
          if (next == k) break;
          k = next;
          if ((nodes[r.node_path[k]].px - node.px).norm() >= options.turn_baseline_px) break;
        }
        return nodes[r.node_path[k]].px;
      };
      const Eigen::Vector2d d0 = node.px - reach(-1);
      const Eigen::Vector2d d1 = reach(+1) - node.px;
      const bool last_was_turn = !r.goals.empty() && r.goals.back().kind == NodeKind::kHallway;
      const bool too_close = last_was_turn && dist[id] - r.goals.back().along_px < options.turn_baseline_px;
      if (d0.norm() > 1e-9 && d1.norm() > 1e-9 && !too_close) {
        // Image v points down, so a positive cross product (u right, v down) is a right turn.
        const double cross = d0.x() * d1.y() - d0.y() * d1.x();
        const double turn = std::atan2(cross, d0.dot(d1)) * 180.0 / std::numbers::pi;
        if (std::abs(turn) > options.turn_threshold_deg) {
          add_goal(id, std::string(turn > 0 ? "turn right" : "turn left"));
        }
      }
      // Landmarks hanging off this way point (directly, or through one side way point such as a
      // skeleton spur into a door's swing), and other rooms' doors or entries reached from it through
      // unlabelled way points off the path (a spur of several skeleton segments into a door's recess)
      // no farther than a door's reach: three times that door's own door-to-entry leg.
      std::vector<int> near;
      {
        std::vector<std::pair<int, std::pair<int, double>>> stack = {{id, {0, 0.0}}};  // node, (hops, px)
        std::set<int> seen = {id};
        while (!stack.empty()) {
          const auto [u, hd] = stack.back();
          stack.pop_back();
          for (auto [v, w] : s.Neighbours(u)) {
            if (on_path.count(v) || seen.count(v)) continue;
            seen.insert(v);
            const int hops = hd.first + 1;
            const double along = hd.second + w;
            const SchemaNode& nv = nodes[v];
            if (nv.kind == NodeKind::kHallway && nv.label.empty()) {
              if (hops < kMaxSideHops) stack.push_back({v, {hops, along}});
              continue;
            }
            if (nv.kind == NodeKind::kLandmark) {
              if (hops <= 2) near.push_back(v);
              continue;
            }
            double leg = 0.0;  // the door's own door-to-entry leg
            for (auto [x, wx] : s.Neighbours(v)) {
              if (nodes[x].label == nv.label && nodes[x].kind != nv.kind && nodes[x].kind != NodeKind::kRoom) leg = wx;
            }
            if (hops <= 2 || along <= kDoorReach * leg) near.push_back(v);
          }
        }
      }
      for (int v : near) {
        if (on_path.count(v) || reported.count(v)) continue;
        const bool entry = nodes[v].kind == NodeKind::kDoor ||
                           (nodes[v].kind == NodeKind::kHallway && !nodes[v].label.empty());
        if (nodes[v].kind == NodeKind::kLandmark) {
          reported.insert(v);
          hanging.push_back({{"landmark", nodes[v].label, dist[id]}, v});
        } else if (entry && nodes[v].label != to_label && nodes[v].label != from_label &&
                   !reported_rooms.count(nodes[v].label)) {
          reported.insert(v);
          reported_rooms.insert(nodes[v].label);
          hanging.push_back({{"door", nodes[v].label, dist[id]}, v});
        }
      }
    }
  }
  // A landmark hanging off a way point is passed only where it lies beside the hallway part of the
  // path, more than end_margin_px inside its first and last way points: the skeleton node that a
  // door's entry joins can be metres away, and the doors beside the start's (behind the walker),
  // facing the destination's or beyond it would count too. It is passed where it projects onto the
  // path.
  size_t first = r.node_path.size(), last = 0;
  for (size_t k = 0; k < r.node_path.size(); ++k) {
    if (nodes[r.node_path[k]].kind == NodeKind::kHallway) first = std::min(first, k), last = k;
  }
  for (auto& [l, v] : hanging) {
    if (first >= last) break;  // no hallway leg to pass anything on
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = first + 1; k <= last; ++k) {
      const Eigen::Vector2d p0 = nodes[r.node_path[k - 1]].px, p1 = nodes[r.node_path[k]].px;
      const Eigen::Vector2d u = p1 - p0;
      const double t = u.squaredNorm() > 0 ? std::clamp((nodes[v].px - p0).dot(u) / u.squaredNorm(), 0.0, 1.0) : 0.0;
      const double d = (nodes[v].px - (p0 + t * u)).norm();
      if (d < best) {
        best = d;
        l.along_px = dist[r.node_path[k - 1]] + t * (dist[r.node_path[k]] - dist[r.node_path[k - 1]]);
      }
    }
    const double m = options.end_margin_px;
    if (l.along_px > dist[r.node_path[first]] + m && l.along_px < dist[r.node_path[last]] - m) {
      r.landmarks.push_back(l);
    }
  }
  std::stable_sort(r.landmarks.begin(), r.landmarks.end(),
                   [](const PassedLandmark& x, const PassedLandmark& y) { return x.along_px < y.along_px; });
  return r;
}

Route Unknown(RouteStatus status, const Schema& s, const std::string& label) {
  Route r;
  r.scale_m_per_px = s.scale_m_per_px();
  r.status = status;
  r.message = "unknown label \"" + label + "\" (" + Suggest(s, label) + ")";
  return r;
}

}  // namespace

// The shortest route over every pair of start and end nodes (a landmark word printed several times
// names several); when none routes, the first pair's failure.
Route ShortestBetween(const Schema& s, const std::vector<int>& as, const std::vector<int>& bs,
                      const std::string& from, const std::string& to, const RouteOptions& options) {
  Route best;
  bool have = false;
  for (int a : as) {
    for (int b : bs) {
      Route r = RouteBetween(s, a, b, from, to, options);
      if (!have || (r.ok() && (!best.ok() || r.length_px < best.length_px))) {
        best = std::move(r);
        have = true;
      }
    }
  }
  return best;
}

Route PlanRoute(const Schema& s, const std::string& from, const std::string& to,
                const RouteOptions& options) {
  options.Validate();
  const std::vector<int> as = s.FindNodes(from), bs = s.FindNodes(to);
  if (as.empty()) return Unknown(RouteStatus::kUnknownFrom, s, from);
  if (bs.empty()) return Unknown(RouteStatus::kUnknownTo, s, to);
  return ShortestBetween(s, as, bs, from, to, options);
}

Route PlanRouteFromPoint(const Schema& s, const Eigen::Vector2d& from_px, const std::string& to,
                         const RouteOptions& options) {
  options.Validate();
  const std::vector<int> bs = s.FindNodes(to);
  if (bs.empty()) return Unknown(RouteStatus::kUnknownTo, s, to);
  int a = -1;
  for (const SchemaNode& node : s.nodes()) {
    if (node.kind == NodeKind::kHallway &&
        (a < 0 || (node.px - from_px).squaredNorm() < (s.nodes()[a].px - from_px).squaredNorm())) {
      a = node.id;
    }
  }
  if (a < 0) {
    Route r;
    r.scale_m_per_px = s.scale_m_per_px();
    r.message = "no route to \"" + to + "\": the plan has no hallway to start from";
    return r;
  }
  return ShortestBetween(s, {a}, bs, "here", to, options);
}

std::string FormatRoute(const Route& r) {
  if (!r.ok()) return r.message + "\n";
  std::string out;
  out += "route: " + Distance(r, r.length_px) + ", " + std::to_string(r.goals.size()) +
         " instant goals\n";
  size_t li = 0;
  for (size_t i = 0; i < r.goals.size(); ++i) {
    const InstantGoal& g = r.goals[i];
    while (li < r.landmarks.size() && r.landmarks[li].along_px <= g.along_px) {
      const PassedLandmark& l = r.landmarks[li++];
      out += "    pass " + (l.kind == "door" ? "door of " + l.label : l.label) + " at " +
             Distance(r, l.along_px) + "\n";
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %zu. %s in %s (at %s, pixel %.0f,%.0f)\n", i + 1, g.what.c_str(),
                  Distance(r, g.leg_px).c_str(), Distance(r, g.along_px).c_str(), g.px.x(), g.px.y());
    out += buf;
  }
  return out;
}

}  // namespace navstack
