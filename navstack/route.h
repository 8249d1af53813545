// Shortest routes on a schema's graph (Dijkstra), returned as the instant goals a walker follows and
// the landmarks passed on the way. "No route" and "unknown label" are typed results, not exceptions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "navstack/schema.h"

namespace navstack {

enum class RouteStatus { kOk, kUnknownFrom, kUnknownTo, kNoRoute };

struct InstantGoal {
  int node_id = -1;
  NodeKind kind = NodeKind::kHallway;
  std::string label;
  std::string what;             // "leave room 1013", "door of 1013", "turn left", "arrive at 1005"...
  Eigen::Vector2d px{0, 0};
  double leg_px = 0.0;          // from the previous goal along the route
  double along_px = 0.0;        // from the start along the route
};

struct PassedLandmark {
  std::string kind;   // a landmark's kind, or "door" for another room's door on the way
  std::string label;
  double along_px = 0.0;
};

struct Route {
  RouteStatus status = RouteStatus::kNoRoute;
  std::string message;                  // for a failure: one line, with the closest known labels
  std::vector<int> node_path;
  std::vector<InstantGoal> goals;       // in order; the last is the destination
  std::vector<PassedLandmark> landmarks;  // in order of passing
  double length_px = 0.0;
  std::optional<double> scale_m_per_px;  // copied from the schema

  bool ok() const { return status == RouteStatus::kOk; }
  std::optional<double> Metres(double px) const {
    return scale_m_per_px ? std::optional<double>(px * *scale_m_per_px) : std::nullopt;
  }
};

struct RouteOptions {
  double turn_threshold_deg = 30.0;  // a hallway node is a goal where the route turns more than this
  double turn_baseline_px = 24.0;    // directions are taken this far along the route on either side
  // A door or landmark beside the route is passed only this far inside the route's hallway part: not
  // the doors next to the start's or facing the destination's (16 px: 0.8 m on a 0.05 m/px plan).
  double end_margin_px = 16.0;
  void Validate() const;             // throws wf::InputError naming the field
};

// Route from the room (or landmark) labelled `from` to the one labelled `to`; a landmark word printed
// several times (EXIT at each exit) names several nodes, and the route is the shortest over them at
// either end (node_path says which). Thread-safe (const).
Route PlanRoute(const Schema& schema, const std::string& from, const std::string& to,
                const RouteOptions& options = {});

// Route from a point of the plan (pixels: where the walker stands, e.g. a corridor) to the room or
// landmark labelled `to` (the nearest by route of several so labelled): it starts at the hallway way
// point nearest the point. Thread-safe (const).
Route PlanRouteFromPoint(const Schema& schema, const Eigen::Vector2d& from_px, const std::string& to,
                         const RouteOptions& options = {});
// The route as lines a user reads: goals and landmarks, with distances (metres when a scale is known).
std::string FormatRoute(const Route& route);

}  // namespace navstack
