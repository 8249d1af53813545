#include "scenarios/plan_eval.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include <Eigen/LU>
#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "navstack/route.h"
#include "worlds/annotations.h"
#include "worlds/plan_generator.h"
#include "worlds/plan_truth.h"

namespace scenarios {
namespace {

using Vec = Eigen::Vector2d;

bool IsRoomName(const std::string& s) {
  static const std::regex kRoom("^[A-Za-z]?[0-9]{3,5}[A-Za-z]?$");
  return std::regex_match(s, kRoom);
}

cv::Mat ReadPlanImage(const std::filesystem::path& p) {
  const cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (m.empty() || m.depth() != CV_8U) throw wf::InputError(p.string() + ": not a readable 8-bit image");
  return m;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/* Rooms: by label, then position (after `offset`); doors: our door of room X near one of X's doors. */
void ScoreRoomsAndDoors(const navstack::Schema& s, const std::map<std::string, Vec>& truth_rooms,
                        const std::map<std::string, std::vector<Vec>>& truth_doors, const Vec& offset,
                        const PlanEvalOptions& o, PlanScore* score) {
  score->truth_rooms = static_cast<int>(truth_rooms.size());
  score->detected_rooms = static_cast<int>(s.rooms().size());
  for (const auto& [label, px] : truth_rooms) {
    const navstack::SchemaRoom* r = s.FindRoom(label);
    if (r && (r->label_px + offset - px).norm() <= o.label_tolerance_px) ++score->found_rooms;
    else score->missed.push_back(label);
  }
  for (const navstack::SchemaRoom& r : s.rooms()) {
    if (!truth_rooms.count(r.label)) score->wrong.push_back(r.label);
  }
  for (const auto& [label, doors] : truth_doors) {
    if (!truth_rooms.count(label)) continue;
    ++score->truth_doors;
    const navstack::SchemaRoom* r = s.FindRoom(label);
    if (!r || !r->door_px) continue;
    for (const Vec& d : doors) {
      if ((*r->door_px + offset - d).norm() <= o.door_tolerance_px) {
        ++score->associated_doors;
        break;
      }
    }
  }
}

}  // namespace

void GeneratedEvalOptions::Validate() const {
  if (count < 1 || count > 10000) throw wf::InputError("--generated = " + std::to_string(count) + ": must be in [1, 10000]");
  if (!layout.empty() && layout != "double" && layout != "L" && layout != "T" && layout != "loop") {
    throw wf::InputError("--layout = \"" + layout + "\": must be one of double, L, T, loop");
  }
  if (!wall_style.empty() && wall_style != "solid" && wall_style != "double") {
    throw wf::InputError("--style = \"" + wall_style + "\": must be solid or double");
  }
  if (rooms < 10 || rooms > 60) throw wf::InputError("--rooms = " + std::to_string(rooms) + ": must be in [10, 60]");
}

std::vector<PlanScore> EvaluateCmuq(const std::filesystem::path& dir, navstack::PlanParser& parser,
                                    const PlanEvalOptions& o) {
  if (!std::filesystem::is_directory(dir)) throw wf::InputError(dir.string() + ": --cmuq must be a folder");
  std::vector<std::filesystem::path> graphs;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".json") graphs.push_back(e.path());
  }
  std::sort(graphs.begin(), graphs.end());
  std::vector<PlanScore> out;
  for (const auto& g : graphs) {
    const std::filesystem::path image = dir / (g.stem().string() + "-labelled.png");
    std::filesystem::path found;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      std::string a = e.path().filename().string(), b = image.filename().string();
      std::transform(a.begin(), a.end(), a.begin(), ::tolower);
      std::transform(b.begin(), b.end(), b.begin(), ::tolower);
      if (a == b) found = e.path();
    }
    if (found.empty()) continue;  // a graph without its image is not scored
    // The graph through the strict reader (worlds/annotations.h); rooms and doors by this scorer's own
    // naming rules, the ones PlanParser's labels are compared under.
    const worlds::PlanAnnotations graph = worlds::ReadPlanAnnotations(g);
    std::map<std::string, Vec> rooms;
    std::map<std::string, std::vector<Vec>> doors;
    static const std::regex kDoor("^(.+)_door(_[0-9]+)?$");
    for (const worlds::AnnotationNode& n : graph.nodes) {
      std::smatch m;
      if (IsRoomName(n.name)) rooms[n.name] = n.px;
      else if (std::regex_match(n.name, m, kDoor)) doors[m[1]].push_back(n.px);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const navstack::PlanParse parse = parser.Parse(ReadPlanImage(found));
    PlanScore score;
    score.name = found.filename().string();
    score.parse_ms = parse.timings.total.count();
    (void)t0;
    // The hand-placed graph is shifted from the image: remove the median offset of the labels found.
    std::vector<double> dx, dy;
    for (const auto& [label, px] : rooms) {
      if (const auto* r = parse.schema.FindRoom(label)) dx.push_back(px.x() - r->label_px.x()), dy.push_back(px.y() - r->label_px.y());
    }
    ScoreRoomsAndDoors(parse.schema, rooms, doors, Vec(Median(dx), Median(dy)), o, &score);
    out.push_back(score);
  }
  if (out.empty()) throw wf::InputError(dir.string() + ": no NAME.json with NAME-labelled.png found");
  return out;
}

navstack::Schema TruthSchema(const worlds::PlanTruth& truth) {
  std::vector<const worlds::Room*> with_door;
  for (const worlds::Room& r : truth.rooms) {
    if (truth.FindDoor(r.door_id)) with_door.push_back(&r);
  }
  navstack::Schema::Parts tp;
  tp.image_width = truth.image_width;
  tp.image_height = truth.image_height;
  std::map<int, int> id_of;
  for (const worlds::GraphNode& n : truth.graph_nodes) {
    id_of[n.id] = static_cast<int>(tp.nodes.size());
    tp.nodes.push_back({static_cast<int>(tp.nodes.size()), navstack::NodeKind::kHallway, "", n.px});
  }
  for (const worlds::GraphEdge& e : truth.graph_edges) {
    if (id_of.count(e.a) && id_of.count(e.b)) tp.edges.push_back({id_of[e.a], id_of[e.b], e.length_px});
  }
  for (const worlds::Room* r : with_door) {
    const worlds::Door* d = truth.FindDoor(r->door_id);
    const int room = static_cast<int>(tp.nodes.size());
    tp.nodes.push_back({room, navstack::NodeKind::kRoom, r->label, r->label_px});
    const Vec door_px = 0.5 * (d->hinge_px + d->latch_px);
    tp.nodes.push_back({room + 1, navstack::NodeKind::kDoor, r->label, door_px});
    tp.edges.push_back({room, room + 1, (r->label_px - door_px).norm()});
    // Join the door to the truth graph at its anchor node (by label), else the nearest node.
    int best = -1;
    double best_d = 1e18;
    for (const worlds::GraphNode& n : truth.graph_nodes) {
      const double dd = n.label == r->label ? -1.0 : (n.px - d->anchor_px).norm();
      if (dd < best_d) best_d = dd, best = id_of[n.id];
    }
    if (best >= 0) tp.edges.push_back({room + 1, best, (door_px - tp.nodes[best].px).norm()});
  }
  return navstack::Schema::Build(std::move(tp), "truth graph");
}

PlanScore ScoreAgainstTruth(const std::string& name, const worlds::PlanTruth& truth,
                            const navstack::PlanParse& parse, const PlanEvalOptions& o, std::mt19937& rng) {
  auto map = [&](const Vec& p) -> Vec {
    if (!truth.H_snapshot_plan) return p;
    const Eigen::Vector3d q = *truth.H_snapshot_plan * Eigen::Vector3d(p.x(), p.y(), 1.0);
    return q.head<2>() / q.z();
  };
  // Back from the parse's (snapshot) pixels to clean-plan pixels, where the scale is known.
  const Eigen::Matrix3d Hinv = truth.H_snapshot_plan ? Eigen::Matrix3d(truth.H_snapshot_plan->inverse())
                                                     : Eigen::Matrix3d::Identity();
  auto unmap = [&](const Vec& p) -> Vec {
    const Eigen::Vector3d q = Hinv * Eigen::Vector3d(p.x(), p.y(), 1.0);
    return q.head<2>() / q.z();
  };
  PlanScore score;
  score.name = name;
  score.parse_ms = parse.timings.total.count();
  std::map<std::string, Vec> rooms;
  std::map<std::string, std::vector<Vec>> doors;
  for (const worlds::Room& r : truth.rooms) {
    rooms[r.label] = map(r.label_px);
    if (const worlds::Door* d = truth.FindDoor(r.door_id)) doors[r.label].push_back(map(0.5 * (d->hinge_px + d->latch_px)));
  }
  PlanEvalOptions tight = o;
  tight.label_tolerance_px = 0.5 * o.label_tolerance_px;
  ScoreRoomsAndDoors(parse.schema, rooms, doors, Vec::Zero(), tight, &score);
  // Anchor error (metres) for rooms whose door we associated.
  for (const worlds::Room& r : truth.rooms) {
    const worlds::Door* d = truth.FindDoor(r.door_id);
    const navstack::SchemaRoom* ours = parse.schema.FindRoom(r.label);
    if (d && ours && ours->entry_px && ours->door_px &&
        (*ours->door_px - map(0.5 * (d->hinge_px + d->latch_px))).norm() <= o.door_tolerance_px) {
      score.anchor_error_m.push_back((unmap(*ours->entry_px) - d->anchor_px).norm() * truth.scale_m_per_px);
    }
  }
  // Route agreement on random room pairs: same rooms' doors passed, length within 5 %. The truth
  // route is Dijkstra on the truth graph between the rooms' anchor nodes plus the door legs.
  std::vector<const worlds::Room*> with_door;
  for (const worlds::Room& r : truth.rooms) {
    if (truth.FindDoor(r.door_id)) with_door.push_back(&r);
  }
  if (with_door.size() >= 2 && !truth.graph_nodes.empty()) {
    const navstack::Schema ts = TruthSchema(truth);
    std::uniform_int_distribution<size_t> pick(0, with_door.size() - 1);
    for (int k = 0; k < o.route_pairs; ++k) {
      const size_t a = pick(rng), b = pick(rng);
      if (a == b) continue;
      ++score.routes;
      const navstack::Route rt = navstack::PlanRoute(ts, with_door[a]->label, with_door[b]->label);
      const navstack::Route rp = navstack::PlanRoute(parse.schema, with_door[a]->label, with_door[b]->label);
      if (!rt.ok() || !rp.ok()) continue;
      std::vector<std::string> pt, pp;
      for (const auto& l : rt.landmarks) if (l.kind == "door") pt.push_back(l.label);
      for (const auto& l : rp.landmarks) if (l.kind == "door") pp.push_back(l.label);
      // Snapshot routes are measured in clean-plan pixels (node to node), so that the lengths compare.
      double ours_px = rp.length_px;
      if (truth.H_snapshot_plan) {
        ours_px = 0;
        for (size_t k = 1; k < rp.node_path.size(); ++k) {
          ours_px += (unmap(parse.schema.nodes()[rp.node_path[k]].px) - unmap(parse.schema.nodes()[rp.node_path[k - 1]].px)).norm();
        }
      }
      if (pt == pp && std::abs(ours_px - rt.length_px) <= 0.05 * rt.length_px) ++score.routes_agree;
    }
  }
  return score;
}

std::vector<PlanScore> EvaluateGenerated(const GeneratedEvalOptions& g, navstack::PlanParser& parser,
                                         const PlanEvalOptions& o) {
  g.Validate();
  static const char* const kLayouts[] = {"double", "L", "T", "loop"};
  static const char* const kStyles[] = {"solid", "double"};
  std::mt19937 rng(o.seed);
  std::vector<PlanScore> out;
  for (int i = 0; i < g.count; ++i) {
    worlds::PlanGeneratorOptions p;
    p.seed = g.first_seed + static_cast<unsigned>(i);
    p.layout = g.layout.empty() ? kLayouts[i % 4] : g.layout;
    p.wall_style = g.wall_style.empty() ? kStyles[(i / 4) % 2] : g.wall_style;
    p.rooms = g.rooms;
    p.snapshot = g.snapshot;
    const worlds::GeneratedPlan plan = worlds::GeneratePlan(p);
    const navstack::PlanParse parse = parser.Parse(plan.image);
    const std::string name = "seed " + std::to_string(p.seed) + " " + p.layout + " " + p.wall_style +
                             (g.snapshot ? " snap" : "");
    out.push_back(ScoreAgainstTruth(name, plan.truth, parse, o, rng));
  }
  return out;
}

std::vector<PlanScore> EvaluateTruthDir(const std::filesystem::path& dir, navstack::PlanParser& parser,
                                        const PlanEvalOptions& o) {
  if (!std::filesystem::is_directory(dir)) throw wf::InputError(dir.string() + ": --truth-dir must be a folder");
  std::vector<std::filesystem::path> folders;
  if (std::filesystem::exists(dir / "plan_truth.json")) folders.push_back(dir);
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_directory() && std::filesystem::exists(e.path() / "plan_truth.json") &&
        std::filesystem::exists(e.path() / "plan.png")) {
      folders.push_back(e.path());
    }
  }
  std::sort(folders.begin(), folders.end());
  std::mt19937 rng(o.seed);
  std::vector<PlanScore> out;
  for (const auto& f : folders) {
    const worlds::PlanTruth truth = worlds::ReadPlanTruth(f / "plan_truth.json");
    const navstack::PlanParse parse = parser.Parse(ReadPlanImage(f / "plan.png"));
    std::string name = std::filesystem::relative(f, dir).string();
    if (name == ".") name = f.filename().string();
    out.push_back(ScoreAgainstTruth(name, truth, parse, o, rng));
  }
  if (out.empty()) throw wf::InputError(dir.string() + ": no folder with plan.png and plan_truth.json");
  return out;
}

std::string FormatScores(const std::vector<PlanScore>& scores) {
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-32s %9s %9s %9s %11s %10s %8s %9s\n", "plan", "recall", "precision",
                "rooms", "door assoc", "anchor m", "routes", "parse ms");
  o << buf;
  PlanScore sum;
  std::vector<double> all_anchor;
  auto pct = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  auto line = [&](const PlanScore& s) {
    double anchor = 0;
    for (double e : s.anchor_error_m) anchor += e;
    const std::string a = s.anchor_error_m.empty() ? "-" : std::to_string(anchor / s.anchor_error_m.size()).substr(0, 5);
    const int right = s.detected_rooms - static_cast<int>(s.wrong.size());
    std::snprintf(buf, sizeof buf, "%-32s %8.1f%% %8.1f%% %4d/%-4d %5d/%-4d %10s %4d/%-3d %9.0f\n",
                  s.name.substr(0, 32).c_str(), pct(s.found_rooms, s.truth_rooms), pct(right, s.detected_rooms),
                  s.found_rooms, s.truth_rooms, s.associated_doors, s.truth_doors, a.c_str(), s.routes_agree,
                  s.routes, s.parse_ms);
    o << buf;
  };
  for (const PlanScore& s : scores) {
    line(s);
    sum.truth_rooms += s.truth_rooms, sum.found_rooms += s.found_rooms, sum.detected_rooms += s.detected_rooms;
    sum.truth_doors += s.truth_doors, sum.associated_doors += s.associated_doors;
    sum.routes += s.routes, sum.routes_agree += s.routes_agree, sum.parse_ms += s.parse_ms / scores.size();
    for (double e : s.anchor_error_m) sum.anchor_error_m.push_back(e);
    for (const auto& w : s.wrong) sum.wrong.push_back(w);
  }
  sum.name = "ALL (" + std::to_string(scores.size()) + ", mean parse ms)";
  line(sum);
  for (const PlanScore& s : scores) {
    std::string m, w;
    for (const auto& x : s.missed) m += " " + x;
    for (const auto& x : s.wrong) w += " " + x;
    if (!m.empty() || !w.empty()) o << "  " << s.name << ": missed" << (m.empty() ? " -" : m) << "; not in truth" << (w.empty() ? " -" : w) << "\n";
  }
  return o.str();
}

nlohmann::json ScoresToJson(const std::vector<PlanScore>& scores) {
  nlohmann::json arr = nlohmann::json::array();
  for (const PlanScore& s : scores) {
    double anchor = 0;
    for (double e : s.anchor_error_m) anchor += e;
    arr.push_back({{"name", s.name}, {"truth_rooms", s.truth_rooms}, {"found_rooms", s.found_rooms},
                   {"detected_rooms", s.detected_rooms}, {"truth_doors", s.truth_doors},
                   {"associated_doors", s.associated_doors},
                   {"mean_anchor_error_m", s.anchor_error_m.empty() ? nlohmann::json(nullptr) : nlohmann::json(anchor / s.anchor_error_m.size())},
                   {"routes", s.routes}, {"routes_agree", s.routes_agree}, {"parse_ms", s.parse_ms},
                   {"missed", s.missed}, {"not_in_truth", s.wrong}});
  }
  PlanScore t;
  double ms = 0;
  std::vector<double> anchor_all;
  for (const PlanScore& s : scores) {
    t.truth_rooms += s.truth_rooms, t.found_rooms += s.found_rooms, t.detected_rooms += s.detected_rooms;
    t.truth_doors += s.truth_doors, t.associated_doors += s.associated_doors;
    t.routes += s.routes, t.routes_agree += s.routes_agree, ms += s.parse_ms;
    for (double e : s.anchor_error_m) anchor_all.push_back(e);
    t.wrong.insert(t.wrong.end(), s.wrong.begin(), s.wrong.end());
  }
  auto ratio = [](int a, int b) { return b > 0 ? nlohmann::json(static_cast<double>(a) / b) : nlohmann::json(nullptr); };
  double anchor_sum = 0;
  for (double e : anchor_all) anchor_sum += e;
  const nlohmann::json summary = {
      {"plans", scores.size()},
      {"recall", ratio(t.found_rooms, t.truth_rooms)},
      {"precision", ratio(t.detected_rooms - static_cast<int>(t.wrong.size()), t.detected_rooms)},
      {"door_association", ratio(t.associated_doors, t.truth_doors)},
      {"mean_anchor_error_m", anchor_all.empty() ? nlohmann::json(nullptr) : nlohmann::json(anchor_sum / anchor_all.size())},
      {"route_agreement", ratio(t.routes_agree, t.routes)},
      {"mean_parse_ms", scores.empty() ? 0.0 : ms / scores.size()}};
  return {{"summary", summary}, {"plans", arr}};
}

}  // namespace scenarios
