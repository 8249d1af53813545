#include "navstack/navigator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"

namespace navstack {

void NavigatorOptions::Validate() const {
  perception.Validate();
  guidance.Validate();
  route.Validate();
}

PlanRegistration PlanRegistration::PlanMetres(double m_per_px, int image_rows) {
  if (!(m_per_px > 0) || !std::isfinite(m_per_px)) {
    throw wf::InputError("plan registration: scale_m_per_px = " + std::to_string(m_per_px) + ": must be positive");
  }
  if (image_rows < 1) {
    throw wf::InputError("plan registration: image rows = " + std::to_string(image_rows) + ": must be at least 1");
  }
  PlanRegistration r;
  r.T_world_plan.linear() << m_per_px, 0, 0, -m_per_px;
  r.T_world_plan.translation() << 0, (image_rows - 1) * m_per_px;
  char b[160];
  std::snprintf(b, sizeof(b), "plan metres: %.4f m/px, y up from the bottom row of a %d-row image", m_per_px,
                image_rows);
  r.description = b;
  return r;
}

Navigator::Navigator(const Schema& schema, const PlanRegistration& registration, sensors::RgbdSource& source,
                     Localizer& localizer, belt_model::Belt& belt, belt_model::CuePolicy& policy,
                     SpeechSink& speech, const NavigatorOptions& options)
    : schema_(schema), registration_(registration), source_(source), localizer_(localizer), belt_(belt),
      policy_(policy), speech_(speech), options_(options), perception_(options.perception) {
  options_.Validate();
}

void Navigator::Emit(const GuidanceEvent& e, std::chrono::nanoseconds now) {
  events_.push_back({now, e});
  speech_.Say(e.message, now);
}

namespace {

// The schema with every node labelled `label` except the one nearest `near_px` renamed "<label>#n", so
// that routing by label starts where the walker is.
// The landmark nodes labelled `label` (into `same`) and the id of the one nearest `near_px` (-1: none).
int NearestLandmark(const Schema& s, const std::string& label, const Eigen::Vector2d& near_px, std::vector<int>* same) {
  for (const SchemaNode& n : s.nodes()) {
    if (n.kind == NodeKind::kLandmark && EditDistance(n.label, label) == 0) same->push_back(n.id);
  }
  int keep = -1;
  for (int id : *same) {
    if (keep < 0 || (s.nodes()[id].px - near_px).norm() < (s.nodes()[keep].px - near_px).norm()) keep = id;
  }
  return keep;
}

Schema KeepNearestLabel(const Schema& s, const std::string& label, const Eigen::Vector2d& near_px) {
  std::vector<int> same;
  const int keep = NearestLandmark(s, label, near_px, &same);
  if (same.size() < 2) return s;
  Schema::Parts parts{s.image_width(), s.image_height(), s.scale_m_per_px().value_or(0.0), s.rooms(), s.landmarks(),
                      s.nodes(), s.edges()};
  int k = 2;
  for (int id : same) {
    if (id != keep) parts.nodes[id].label.append("#").append(std::to_string(k++));
  }
  return Schema::Build(std::move(parts), "schema (start label disambiguated)");
}

}  // namespace

std::optional<Eigen::Vector2d> StartPlacePx(const Schema& schema, const std::string& label,
                                            const Eigen::Vector2d& near_px) {
  if (const SchemaRoom* room = schema.FindRoom(label); room && room->door_px) return *room->door_px;
  std::vector<int> same;
  if (const int id = NearestLandmark(schema, label, near_px, &same); id >= 0) return schema.nodes()[id].px;
  if (const int id = schema.FindNode(label); id >= 0) return schema.nodes()[id].px;
  return std::nullopt;
}

const Route& Navigator::Start(const std::string& from, const std::string& to, std::chrono::nanoseconds now,
                              std::optional<Eigen::Vector2d> near_m) {
  if (near_m) schema_ = KeepNearestLabel(schema_, from, registration_.T_world_plan.inverse() * *near_m);
  route_ = PlanRoute(schema_, from, to, options_.route);
  guidance_.reset();
  if (!route_.ok()) {
    Emit(Announce(Outcome::kNoRoute, route_.message), now);
    belt_model::CueRequest stop;
    stop.stop = true;
    policy_.Drive(belt_, stop, now);
    return route_;
  }
  // Plan pixels to metres through the registration (not the schema's own scale, which may be unknown).
  std::vector<GuidanceGoal> goals;
  const double m_per_px = registration_.T_world_plan.linear().col(0).norm();
  for (const InstantGoal& g : route_.goals) {
    goals.push_back({registration_.ToWorld(g.px), g.what, g.along_px * m_per_px});
  }
  // Kinks of the parsed hallway skeleton give clusters of goals a few decimetres apart: a walker cannot
  // follow sub-metre zig-zags, and each would stop them at a "turn". Of each cluster (goals closer than
  // min_goal_spacing_m to the last kept one) the first is kept; doors and the destination always are.
  std::vector<GuidanceGoal> merged;
  for (size_t i = 0; i < goals.size(); ++i) {
    const bool keep = i == 0 || i + 1 == goals.size() || goals[i].what.rfind("door of", 0) == 0 ||
                      (goals[i].position_m - merged.back().position_m).norm() >= options_.min_goal_spacing_m;
    if (keep) merged.push_back(goals[i]);
  }
  goals = std::move(merged);
  // A door is entered square: an approach goal is put `door_approach_m` in front of it on the line from
  // the goal after it through the door, replacing a goal that lay within a metre of that point.
  merged.clear();
  for (size_t i = 0; i < goals.size(); ++i) {
    if (i + 1 < goals.size() && goals[i].what.rfind("door of", 0) == 0) {
      const Eigen::Vector2d axis = goals[i + 1].position_m - goals[i].position_m;
      if (axis.norm() > 0.2) {
        const Eigen::Vector2d approach = goals[i].position_m - options_.door_approach_m * axis.normalized();
        if (!merged.empty() && merged.size() > 1 && (merged.back().position_m - approach).norm() < 1.0) merged.pop_back();
        merged.push_back({approach, "in front of the " + goals[i].what, goals[i].along_m - options_.door_approach_m});
      }
    }
    merged.push_back(goals[i]);
  }
  goals = std::move(merged);
  std::vector<GuidanceLandmark> landmarks;
  for (const PassedLandmark& l : route_.landmarks) {
    GuidanceLandmark gl{l.kind, l.label, l.along_px * m_per_px, std::nullopt};
    const int node = schema_.FindNode(l.label);
    if (const SchemaRoom* room = schema_.FindRoom(l.label); room && room->door_px) {
      gl.position_m = registration_.ToWorld(*room->door_px);
    } else if (node >= 0) {
      gl.position_m = registration_.ToWorld(schema_.nodes()[node].px);
    }
    landmarks.push_back(gl);
  }
  const Eigen::Vector2d route_start_m = registration_.ToWorld(schema_.nodes()[route_.node_path.front()].px);
  guidance_.emplace(std::move(goals), std::move(landmarks), options_.guidance, route_start_m);
  char detail[256];
  std::snprintf(detail, sizeof(detail), "To %s, about %.0f metres, %zu instant goals. First: %s.", to.c_str(),
                route_.length_px * m_per_px, route_.goals.size(), route_.goals.front().what.c_str());
  Emit(Announce(Outcome::kRouteStarted, detail), now);
  return route_;
}

const std::vector<GuidanceGoal>& Navigator::goals_m() const {
  static const std::vector<GuidanceGoal> kNone;
  return guidance_ ? guidance_->goals() : kNone;
}

std::vector<TimedEvent> Navigator::TakeEvents() { return std::exchange(events_, {}); }

std::optional<NavigatorStep> Navigator::Step() {
  using Clock = std::chrono::steady_clock;
  if (!guidance_) return std::nullopt;
  NavigatorStep s;
  auto t = Clock::now();
  auto lap = [&t]() {
    const auto n = Clock::now();
    const NavigatorStep::Ms d = n - t;
    t = n;
    return d;
  };
  std::optional<sensors::RgbdFrame> frame = source_.Next();
  if (!frame) return std::nullopt;
  s.source_ms = lap();
  s.time = frame->timestamp;
  s.estimate = localizer_.Update(*frame);
  s.localization_ms = lap();
  if (s.estimate.valid) {
    s.obstacles = perception_.Perceive(*frame, s.estimate.T_world_camera, s.estimate.position_m,
                                       s.estimate.heading_rad);
  }
  s.perception_ms = lap();
  s.guidance = guidance_->Update(s.estimate, s.obstacles, s.time);
  localizer_.SetWalkerHeld(s.guidance.uncertain);
  for (const GuidanceEvent& e : s.guidance.events) Emit(e, s.time);
  // Re-cue: a side cue held for recue_s while the walker still heads well off it is interrupted by one
  // "on course" frame, so that the person feels it afresh (a person who misjudged a steady motor gets
  // no other correction from a belt that does not change).
  belt_model::CueRequest request = s.guidance.request;
  const bool side_cue = policy_.current().kind == belt_model::BeltCommand::Kind::kCue;
  if (policy_.changes() != last_changes_) {
    last_changes_ = policy_.changes();
    cue_since_ = s.time;
  }
  if (side_cue && !request.stop && std::chrono::duration<double>(s.time - cue_since_).count() > options_.recue_s &&
      std::abs(request.heading_error_rad) > options_.recue_error_deg * M_PI / 180.0) {
    request.heading_error_rad = 0.0;
  }
  policy_.Drive(belt_, request, s.time);
  s.command = policy_.current();
  s.guidance_ms = lap() - s.guidance.prediction_ms;
  s.prediction_ms = s.guidance.prediction_ms;
  return s;
}

}  // namespace navstack
