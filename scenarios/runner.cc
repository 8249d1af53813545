#include "scenarios/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <queue>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "belt_model/belt_geometry.h"
#include "belt_model/cue_policy.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/folder_lock.h"
#include "common/text.h"
#include "navstack/door_sign.h"
#include "navstack/localization.h"
#include "navstack/localization/plan_localizer.h"
#include "navstack/localization/vo_localizer.h"
#include "navstack/navigator.h"
#include "navstack/plan_parser.h"
#include "scenarios/espeak_speech.h"
#include "scenarios/report.h"
#include "scenarios/world_output.h"
#include "sensors/depth_io.h"
#include "sensors/fakenect.h"
#include "sensors/kinect_model.h"
#include "sensors/tum_log.h"
#include "sim/avatar.h"
#include "sim/rgbd_renderer.h"
#include "sim/sim_belt.h"
#include "sim/sim_pose_sensor.h"
#include "worlds/building.h"
#include "worlds/mesh_export.h"
#include "worlds/occupancy_grid.h"
#include "worlds/plan_generator.h"

namespace scenarios {
namespace {

using std::chrono::duration;
using std::chrono::nanoseconds;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = M_PI / 180.0;
constexpr double kBodyRadiusM = 0.25;
constexpr double kRecoveredM = 0.5;  // a fault is recovered from once the pose is back this close
// A walker who says where they stand ("at the EXIT", "leaving room 610") is placed within a few
// metres of the label's place (the door of a room, the landmark's node) and not told which way
// they face: the prior mode full starts from.
constexpr double kLabelStartSdM = 3.0;
// The head camera's size when the stack asks for a frame (door signs). Signs faced from 1.5 m read at
// 320x240 too, but seen obliquely down the corridor (2 m before them, 66 degrees from their face)
// 19 of 20 read at 640x480 and 6 of 20 at 320x240 (door_sign_sim_test); a frame costs ~25 ms.
constexpr int kHeadWidth = 640, kHeadHeight = 480;

double Seconds(nanoseconds t) { return duration<double>(t).count(); }

// ---- Occupancy-grid geometry (truth side: placement and scoring) ----

struct GridTools {
  worlds::OccupancyGrid grid;
  cv::Mat clearance_m;  // CV_32F: distance from each cell centre to the nearest occupied cell

  explicit GridTools(worlds::OccupancyGrid g) : grid(std::move(g)) {
    cv::distanceTransform(grid.cells, clearance_m, cv::DIST_L2, 5, CV_32F);
    clearance_m *= grid.resolution_m;
  }
  bool Inside(const Eigen::Vector2i& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.x() < grid.cells.cols && c.y() < grid.cells.rows;
  }
  Eigen::Vector2d World(int col, int row) const {
    return {grid.origin_m.x() + (col + 0.5) * grid.resolution_m,
            grid.origin_m.y() + (grid.cells.rows - 1 - row + 0.5) * grid.resolution_m};
  }
  double Clearance(const Eigen::Vector2d& xy) const {
    const Eigen::Vector2i c = grid.CellOf(xy);
    return Inside(c) ? clearance_m.at<float>(c.y(), c.x()) : 10.0;
  }
  // Nearest cell with at least `min_clear` clearance within `radius_m` of xy.
  std::optional<Eigen::Vector2i> NearestFree(const Eigen::Vector2d& xy, double min_clear, double radius_m) const {
    const Eigen::Vector2i c0 = grid.CellOf(xy);
    const int r = static_cast<int>(radius_m / grid.resolution_m);
    std::optional<Eigen::Vector2i> best;
    int best_d2 = 1 << 30;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i c(c0.x() + dx, c0.y() + dy);
        if (!Inside(c) || clearance_m.at<float>(c.y(), c.x()) < min_clear) continue;
        if (dx * dx + dy * dy < best_d2) { best_d2 = dx * dx + dy * dy; best = c; }
      }
    }
    return best;
  }
  // Cells reachable from `xy` (its nearest cell with `min_clear`, within 1 m) over cells with clearance
  // >= min_clear, 8-connected: CV_8U, 255 = reached; all zero when `xy` has no such cell near it.
  cv::Mat ReachableFrom(const Eigen::Vector2d& xy, double min_clear) const {
    cv::Mat passable = clearance_m >= min_clear;  // 255 / 0
    cv::Mat reached = cv::Mat::zeros(passable.size(), CV_8U);
    const auto seed = NearestFree(xy, min_clear, 1.0);
    if (!seed) return reached;
    cv::floodFill(passable, cv::Point(seed->x(), seed->y()), cv::Scalar(128), nullptr, cv::Scalar(0), cv::Scalar(0), 8);
    return passable == 128;
  }
  // Whether `xy`'s nearest passable cell (within 1 m) is in `reached`.
  bool Reached(const cv::Mat& reached, const Eigen::Vector2d& xy, double min_clear) const {
    const auto c = NearestFree(xy, min_clear, 1.0);
    return c && reached.at<uint8_t>(c->y(), c->x()) != 0;
  }
  // Dijkstra over cells with clearance >= min_clear, 8-connected. `centring` > 0 makes cells near walls
  // dearer (a path along corridor centres, for placing obstacles); 0 gives the geodesic length.
  std::optional<std::vector<Eigen::Vector2d>> Path(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                   double min_clear, double centring, double* length_m) const {
    const auto ca = NearestFree(a, min_clear, 1.0), cb = NearestFree(b, min_clear, 1.0);
    if (!ca || !cb) return std::nullopt;
    const int W = grid.cells.cols, H = grid.cells.rows;
    std::vector<double> dist(static_cast<size_t>(W) * H, 1e300);
    std::vector<int> prev(dist.size(), -1);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    const int start = ca->y() * W + ca->x(), goal = cb->y() * W + cb->x();
    dist[start] = 0;
    q.push({0, start});
    const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    while (!q.empty()) {
      const auto [d, i] = q.top();
      q.pop();
      if (d > dist[i]) continue;
      if (i == goal) break;
      const int x = i % W, y = i / W;
      for (int k = 0; k < 8; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
        const float cl = clearance_m.at<float>(ny, nx);
        if (cl < min_clear) continue;
        double step = (k < 4 ? 1.0 : M_SQRT2) * grid.resolution_m;
        if (centring > 0) step *= 1.0 + centring * std::max(0.0, 1.2 - cl);
        const int j = ny * W + nx;
        if (d + step < dist[j]) { dist[j] = d + step; prev[j] = i; q.push({dist[j], j}); }
      }
    }
    if (dist[goal] >= 1e300) return std::nullopt;
    std::vector<Eigen::Vector2d> path;
    for (int i = goal; i >= 0; i = prev[i]) path.push_back(World(i % W, i / W));
    std::reverse(path.begin(), path.end());
    double len = 0;
    for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
    if (length_m) *length_m = len;
    return path;
  }
};

double PolylineLength(const std::vector<Eigen::Vector2d>& p) {
  double l = 0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

// Point at fraction f of a polyline and the unit direction there.
std::pair<Eigen::Vector2d, Eigen::Vector2d> AtFraction(const std::vector<Eigen::Vector2d>& p, double f) {
  const double target = f * PolylineLength(p);
  double acc = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    const double seg = (p[i] - p[i - 1]).norm();
    if (acc + seg >= target && seg > 0) {
      // Direction over a longer stretch, so that grid staircase steps do not tilt it.
      const size_t a = i >= 10 ? i - 10 : 0, b = std::min(p.size() - 1, i + 10);
      Eigen::Vector2d dir = p[b] - p[a];
      dir = dir.norm() > 0 ? dir.normalized() : Eigen::Vector2d(1, 0);
      return {p[i - 1] + (p[i] - p[i - 1]) * ((target - acc) / seg), dir};
    }
    acc += seg;
  }
  return {p.back(), Eigen::Vector2d(1, 0)};
}

double DistanceToPolyline(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector2d& x) {
  if (p.empty()) return 0;
  double best = (p.front() - x).norm();
  for (size_t i = 1; i < p.size(); ++i) {
    const Eigen::Vector2d ab = p[i] - p[i - 1];
    const double t = ab.squaredNorm() > 0 ? std::clamp((x - p[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (p[i - 1] + t * ab - x).norm());
  }
  return best;
}

// Distance from `x` to a closed polygon's boundary, 0 inside it.
double DistanceToOutline(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& x) {
  std::vector<cv::Point2f> poly;
  for (const Eigen::Vector2d& q : outline) poly.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  const double signed_m = cv::pointPolygonTest(poly, cv::Point2f(static_cast<float>(x.x()), static_cast<float>(x.y())), true);
  return std::max(0.0, -signed_m);
}

std::string Point(const Eigen::Vector2d& xy) {
  char b[64];
  std::snprintf(b, sizeof(b), "(%.2f, %.2f)", xy.x(), xy.y());
  return b;
}

std::string Hex64(const std::string& s) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : s) { h ^= c; h *= 1099511628211ull; }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Identity of the code that builds worlds: a hash of this executable (the world generator and builder
// are linked into it statically). Part of every cache key, so that a rebuilt program never reuses a
// world an older builder wrote into a long-lived cache such as ~/.cache/wayfinder/worlds.
const std::string& BuilderIdentity() {
  static const std::string id = [] {
    try {
      return Hex64(wf::ReadWholeFile("/proc/self/exe"));
    } catch (const wf::InputError&) {
      return std::string("unknown");
    }
  }();
  return id;
}

std::vector<Eigen::Vector2d> ObstacleOutline(const worlds::ObstacleSpec& o) {
  std::vector<Eigen::Vector2d> out;
  if (o.shape == worlds::ObstacleSpec::Shape::kCylinder) {
    for (int i = 0; i < 24; ++i) {
      const double a = 2 * M_PI * i / 24;
      out.push_back(o.xy_m + o.half_size_m.x() * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  } else {
    const double c = std::cos(o.yaw_rad), s = std::sin(o.yaw_rad);
    for (auto [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const Eigen::Vector2d l(sx * o.half_size_m.x(), sy * o.half_size_m.y());
      out.push_back(o.xy_m + Eigen::Vector2d(c * l.x() - s * l.y(), s * l.x() + c * l.y()));
    }
  }
  return out;
}

std::string CueName(const belt_model::BeltCommand& c) {
  using K = belt_model::BeltCommand::Kind;
  switch (c.kind) {
    case K::kOff: return "off";
    case K::kStop: return "stop";
    case K::kTurnAround: return "turn_around";
    case K::kCue: {
      std::string s = "cue";
      for (size_t i = 0; i < c.motors.size(); ++i) {
        if (c.motors[i].intensity > 0) s += ":" + std::to_string(i);
      }
      return s;
    }
  }
  return "?";
}

// The waist camera of the avatar as the stack's RGB-D source: renders the current sim state.
class AvatarWaistSource : public sensors::RgbdSource {
 public:
  AvatarWaistSource(sim::RgbdRenderer& renderer, mjData& data, const sim::Avatar& avatar)
      : renderer_(renderer), data_(data), avatar_(avatar) {
    intrinsics_ = renderer_.RenderCamera(data_, avatar_.waist_camera_id()).intrinsics;
  }
  std::string name() const override { return "sim:" + avatar_.options().name + "_waist"; }
  sensors::CameraIntrinsics intrinsics() const override { return intrinsics_; }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    sensors::RgbdFrame f = renderer_.RenderCamera(data_, avatar_.waist_camera_id());
    f.timestamp = avatar_.time();
    return f;
  }
  sim::RgbdRenderer& renderer_;
  mjData& data_;
  const sim::Avatar& avatar_;
  sensors::CameraIntrinsics intrinsics_;
};

// Whether sim time `t` falls in one of the scenario's blackouts.
bool InBlackout(const std::vector<ScenarioFault>& faults, std::chrono::nanoseconds t) {
  const double s = std::chrono::duration<double>(t).count();
  for (const ScenarioFault& f : faults) {
    if (f.kind == "blackout" && s >= f.at_s && s < f.at_s + f.duration_s) return true;
  }
  return false;
}

// Decorator: frames taken during a blackout fault come out black with no depth (the camera covered,
// its cable loose), the others unchanged.
class BlackoutSource : public sensors::RgbdSource {
 public:
  BlackoutSource(std::unique_ptr<sensors::RgbdSource> inner, std::vector<ScenarioFault> faults)
      : inner_(std::move(inner)), faults_(std::move(faults)) {}
  std::string name() const override { return inner_->name(); }
  sensors::CameraIntrinsics intrinsics() const override { return inner_->intrinsics(); }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    std::optional<sensors::RgbdFrame> f = inner_->Next();
    if (f && InBlackout(faults_, f->timestamp)) {
      f->rgb.setTo(cv::Scalar::all(0));
      f->depth_m.setTo(cv::Scalar(0));
    }
    return f;
  }
  std::unique_ptr<sensors::RgbdSource> inner_;
  std::vector<ScenarioFault> faults_;
};

// Decorator: hands frames on unchanged and saves each one as the stack saw it (after the sensor model):
// numbered PNGs, a TUM RGB-D log or a fakenect dump. Finish() indexes the log; a run stopped early
// calls it too, so the frames written so far form a valid log.
class RecordingSource : public sensors::RgbdSource {
 public:
  RecordingSource(std::unique_ptr<sensors::RgbdSource> inner, const std::string& format,
                  const std::filesystem::path& dir)
      : inner_(std::move(inner)), format_(format), dir_(dir) {
    if (format_ == "png") wf::EnsureWritableDirectory(dir_);
    if (format_ == "tum") tum_.emplace(dir_);
    if (format_ == "fakenect") fakenect_.emplace(dir_);
  }
  std::string name() const override { return inner_->name(); }
  sensors::CameraIntrinsics intrinsics() const override { return inner_->intrinsics(); }
  void Finish() {
    if (tum_) tum_->Finish();
    if (fakenect_) fakenect_->Finish();
  }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    std::optional<sensors::RgbdFrame> f = inner_->Next();
    if (!f) return f;
    if (format_ == "png") {
      char name[32];
      std::snprintf(name, sizeof(name), "%06ld", frame_);
      sensors::WriteRgbPng(dir_ / (std::string(name) + "_rgb.png"), f->rgb);
      sensors::WriteDepthPng(dir_ / (std::string(name) + "_depth.png"), f->depth_m, sensors::DepthScale::kMillimetres);
    }
    if (tum_) tum_->Write(*f);
    if (fakenect_) fakenect_->Write(*f);
    ++frame_;
    return f;
  }
  std::unique_ptr<sensors::RgbdSource> inner_;
  std::string format_;
  std::filesystem::path dir_;
  std::optional<sensors::TumWriter> tum_;
  std::optional<sensors::FakenectWriter> fakenect_;
  long frame_ = 0;
};

// Everything the truth side prepares before the loop.
struct Prepared {
  cv::Mat plan_image;            // what the stack parses (BGR)
  std::optional<worlds::PlanTruth> truth;  // generated plans
  double scale_m_per_px = 0;
  int image_height = 0;
  std::filesystem::path world_xml;
  std::vector<worlds::ObstacleSpec> obstacles;
  std::unique_ptr<GridTools> grid;  // with obstacles
  Eigen::Vector2d start_m, goal_m;
  double start_heading_rad = 0;
  std::string goal_label;
  std::vector<std::string> known_labels;  // rooms and landmarks the plan shows
  std::string world_source;
  bool cached = false;
};

std::string Closest(const std::vector<std::string>& labels, const std::string& l) {
  std::vector<std::pair<int, std::string>> v;
  for (const std::string& c : labels) v.push_back({navstack::EditDistance(c, l), c});
  std::sort(v.begin(), v.end());
  std::string out;
  for (size_t i = 0; i < v.size() && i < 3; ++i) out += (i ? ", " : "") + v[i].second;
  return out.empty() ? "none" : out;
}

Prepared Prepare(const Scenario& sc, const std::filesystem::path& cache_dir) {
  Prepared p;
  worlds::BuildingOptions bopts;
  std::optional<worlds::BuildingModel> bare;
  std::string key = "v2|builder:" + BuilderIdentity() + "|";
  if (sc.generate) {
    const worlds::PlanGeneratorOptions g = PlanOptionsFor(sc);
    worlds::GeneratedPlan plan = worlds::GeneratePlan(g);
    p.plan_image = plan.image;
    worlds::PlanTruth& t = plan.truth;
    const auto door_of = [&](const std::string& key, const std::string& label) {
      const worlds::Room* room = t.FindRoom(label);
      if (!room) throw wf::InputError(sc.file.string() + ": world.generate." + key + ": room \"" + label + "\" is not on the plan");
      return t.FindDoor(room->door_id);
    };
    // A sealed door: the plan shows a wall where the door was, and the door leaves the truth, so the
    // built world has no opening there either.
    for (const std::string& label : sc.seal_doors) {
      const worlds::Door* door = door_of("seal_doors", label);
      if (!door) continue;
      worlds::DrawWallOverDoor(t, *door, p.plan_image);
      t.walls.push_back({door->hinge_px, door->latch_px, worlds::DoorWallThickness(t, *door)});
      const int sealed_id = door->id;
      t.doors.erase(std::remove_if(t.doors.begin(), t.doors.end(),
                                   [&](const worlds::Door& x) { return x.id == sealed_id; }),
                    t.doors.end());
      for (worlds::Room& r : t.rooms) {
        if (r.door_id == sealed_id) r.door_id = -1;
      }
      for (worlds::Landmark& l : t.landmarks) {
        if (l.door_id == sealed_id) l.door_id = -1;
      }
    }
    // A wrong plan: the wall is drawn on the plan the stack parses only; the truth and the built world
    // keep the door (so the world's cache key does not change).
    for (const std::string& label : sc.plan_walls_over_doors) {
      if (const worlds::Door* door = door_of("plan_walls_over_doors", label)) worlds::DrawWallOverDoor(t, *door, p.plan_image);
    }
    p.scale_m_per_px = t.scale_m_per_px;
    p.image_height = t.image_height;
    for (const worlds::Room& r : t.rooms) p.known_labels.push_back(r.label);
    for (const worlds::Landmark& l : t.landmarks) p.known_labels.push_back(l.label);
    bare = worlds::BuildingModel::FromTruth(t, bopts);
    p.truth = t;
    key += "gen|" + std::to_string(sc.world_seed) + "|" + sc.layout + "|" + std::to_string(sc.rooms) + "|" + sc.style +
           "|" + std::to_string(sc.scale_m_per_px);
    for (const std::string& s : sc.seal_doors) key += "|seal:" + s;
    if (sc.symmetric) key += "|symmetric";
    if (sc.blank_corridor_m > 0) key += "|blank:" + std::to_string(sc.blank_corridor_m);
    p.world_source = "generated plan (seed " + std::to_string(sc.world_seed) + ", " + sc.layout + ", " +
                     std::to_string(sc.rooms) + " rooms";
    if (sc.symmetric) p.world_source += ", symmetric";
    if (sc.blank_corridor_m > 0) {
      char b[64];
      std::snprintf(b, sizeof(b), ", %g m blank corridor", sc.blank_corridor_m);
      p.world_source += b;
    }
    for (const std::string& s : sc.plan_walls_over_doors) p.world_source += ", plan walls over " + s;
    p.world_source += ")";
  } else {
    p.plan_image = cv::imread(sc.plan_image.string(), cv::IMREAD_COLOR);
    if (p.plan_image.empty()) throw wf::InputError(sc.plan_image.string() + ": not an image OpenCV can read");
    p.scale_m_per_px = sc.scale_m_per_px;
    p.image_height = p.plan_image.rows;
    bare = worlds::BuildingModel::FromPlanImage(sc.plan_image, sc.annotations, sc.scale_m_per_px, bopts);
    for (const worlds::RoomInfo& r : bare->rooms()) p.known_labels.push_back(r.label);
    key += "real|" + Hex64(wf::ReadWholeFile(sc.plan_image)) + "|" + Hex64(wf::ReadWholeFile(sc.annotations)) + "|" +
           std::to_string(sc.scale_m_per_px);
    p.world_source = "real plan " + sc.plan_image.filename().string();
  }
  worlds::OccupancyGridOptions gopts;
  const GridTools bare_grid(worlds::MakeOccupancyGrid(*bare, gopts));

  // Start and goal points (truth).
  auto door_front = [&](const std::string& label) -> std::optional<Eigen::Vector2d> {
    if (p.truth) {
      const worlds::Door* door = nullptr;
      if (const worlds::Room* r = p.truth->FindRoom(label)) door = p.truth->FindDoor(r->door_id);
      for (const worlds::Landmark& l : p.truth->landmarks) {
        if (!door && (l.label == label || l.kind == label)) door = p.truth->FindDoor(l.door_id);
      }
      if (door) return p.truth->PixelToWorld(door->anchor_px);
    }
    for (const worlds::DoorPassage& d : bare->doors()) {
      if (d.room == label) return d.centre_m + 0.9 * d.to_corridor;
    }
    return std::nullopt;
  };
  if (std::find(p.known_labels.begin(), p.known_labels.end(), sc.goal) == p.known_labels.end()) {
    throw wf::InputError(sc.file.string() + ": goal: \"" + sc.goal + "\" is not a room on this plan (closest: " +
                         Closest(p.known_labels, sc.goal) + ")");
  }
  p.goal_label = sc.goal;
  std::optional<Eigen::Vector2d> goal_point;
  for (const worlds::RoomInfo& r : bare->rooms()) {
    if (r.label == sc.goal) goal_point = r.label_m;
  }
  if (!goal_point) throw wf::InputError(sc.file.string() + ": goal: room \"" + sc.goal + "\" has no position");
  p.goal_m = *goal_point;
  if (sc.start_xy_m) {
    p.start_m = *sc.start_xy_m;
    if (bare_grid.Clearance(p.start_m) < kBodyRadiusM) {
      char b[160];
      std::snprintf(b, sizeof(b), ": start: (%.2f, %.2f) is inside a wall (or within %.2f m of one)", p.start_m.x(),
                    p.start_m.y(), kBodyRadiusM);
      throw wf::InputError(sc.file.string() + b);
    }
  } else {
    const auto s = door_front(sc.start_label);
    if (!s) {
      throw wf::InputError(sc.file.string() + ": start.label: \"" + sc.start_label +
                           "\" is not a room or landmark with a door on this plan (closest: " +
                           Closest(p.known_labels, sc.start_label) + ")");
    }
    p.start_m = *s;
  }
  // The start must be inside the building: some door of the plan can be walked to from it. (A start
  // outside would run to the time limit; it is bad input.)
  const cv::Mat reachable = bare_grid.ReachableFrom(p.start_m, kBodyRadiusM);
  bool reaches_a_door = false;
  for (const std::string& label : p.known_labels) {
    if (const auto d = door_front(label)) reaches_a_door |= bare_grid.Reached(reachable, *d, kBodyRadiusM);
  }
  if (!reaches_a_door) {
    throw wf::InputError(sc.file.string() + ": start: " + Point(p.start_m) +
                         " is not inside the building: no door of the plan can be walked to from there");
  }
  for (size_t i = 0; i < sc.faults.size(); ++i) {
    const ScenarioFault& f = sc.faults[i];
    if (f.kind != "kidnap") continue;
    const std::string where = sc.file.string() + ": faults[" + std::to_string(i) + "].to: " + Point(f.to_m);
    if (bare_grid.Clearance(f.to_m) < kBodyRadiusM) throw wf::InputError(where + " is inside a wall (or within 0.25 m of one)");
    if (!bare_grid.Reached(reachable, f.to_m, kBodyRadiusM)) {
      throw wf::InputError(where + " cannot be walked to from the start: not inside the same building");
    }
  }
  if (sc.expect == "arrive" && !bare_grid.Reached(reachable, p.goal_m, kBodyRadiusM)) {
    throw wf::InputError(sc.file.string() + ": goal: room \"" + sc.goal + "\" cannot be walked to from the start " +
                         Point(p.start_m) + " in this world (give expect: no_route if that is the point)");
  }
  // The corridor path start -> goal (centred), for obstacles on the route and the start heading.
  const auto centre_path = bare_grid.Path(p.start_m, p.goal_m, kBodyRadiusM + 0.02, 4.0, nullptr);
  if (centre_path && centre_path->size() > 1) {
    const Eigen::Vector2d ahead = AtFraction(*centre_path, std::min(1.0, 1.5 / PolylineLength(*centre_path))).first - p.start_m;
    p.start_heading_rad = sc.start_xy_m ? sc.start_heading_deg * kDeg : std::atan2(ahead.y(), ahead.x());
  } else {
    p.start_heading_rad = sc.start_heading_deg * kDeg;
  }
  // Obstacles.
  auto place = [&](const ScenarioObstacle& o, const Eigen::Vector2d& xy, double yaw, const std::string& item) {
    worlds::ObstacleSpec spec;
    spec.xy_m = xy;
    spec.yaw_rad = yaw;
    if (o.shape == "box") {
      spec.shape = worlds::ObstacleSpec::Shape::kBox;
      spec.half_size_m = 0.5 * o.size_m;
    } else if (o.shape == "mesh") {
      // The bounding box stands in for the mesh wherever the truth side needs an outline (placement,
      // clearance, the report); the world collides with the same box (MuJoCo collides meshes by hull).
      spec.shape = worlds::ObstacleSpec::Shape::kMesh;
      spec.mesh_file = o.mesh;
      spec.mesh_scale = o.mesh_scale;
      spec.half_size_m = worlds::MeshHalfSize(worlds::LoadMeshFile(o.mesh, o.mesh_scale));
      key += "|mesh:" + Hex64(wf::ReadWholeFile(o.mesh));
    } else {
      spec.shape = worlds::ObstacleSpec::Shape::kCylinder;
      spec.half_size_m = {o.radius_m, o.radius_m, 0.5 * o.height_m};
    }
    // The walker stands at the start: an obstacle there is a scenario that cannot begin.
    const double gap_m = DistanceToOutline(ObstacleOutline(spec), p.start_m);
    if (gap_m < kBodyRadiusM + 0.05) {
      char b[200];
      std::snprintf(b, sizeof(b), " at (%.2f, %.2f) covers the start %s: its edge is %.2f m from the walker's centre, "
                    "the body needs %.2f m", xy.x(), xy.y(), Point(p.start_m).c_str(), gap_m, kBodyRadiusM + 0.05);
      throw wf::InputError(sc.file.string() + ": " + item + b);
    }
    p.obstacles.push_back(spec);
  };
  const std::string no_path = ": the goal cannot be walked to from the start, so there is no route to place it on "
                              "(give it x, y)";
  for (size_t i = 0; i < sc.obstacles.size(); ++i) {
    const ScenarioObstacle& o = sc.obstacles[i];
    const std::string item = "obstacles.items[" + std::to_string(i) + "]";
    if (o.xy_m) {
      place(o, *o.xy_m, o.yaw_deg * kDeg, item);
    } else {
      if (!centre_path) throw wf::InputError(sc.file.string() + ": " + item + ".route_fraction" + no_path);
      const auto [xy, dir] = AtFraction(*centre_path, o.route_fraction);
      place(o, xy + o.offset_m * Eigen::Vector2d(-dir.y(), dir.x()), std::atan2(dir.y(), dir.x()) + o.yaw_deg * kDeg,
            item);
    }
  }
  if (sc.random_obstacles > 0) {
    if (!centre_path) {
      throw wf::InputError(sc.file.string() + ": obstacles.random: the goal cannot be walked to from the start, so "
                           "there is no route to place random obstacles beside");
    }
    std::mt19937 rng(sc.random_obstacle_seed);
    std::uniform_real_distribution<double> frac(0.15, 0.85), off(0.25, 0.45);
    std::bernoulli_distribution left(0.5);
    const double length = PolylineLength(*centre_path);
    int placed = 0;
    for (int tries = 0; tries < 500 && placed < sc.random_obstacles; ++tries) {
      const auto [xy0, dir] = AtFraction(*centre_path, frac(rng));
      // Off the centre line to one side, so that the walker can pass on the other.
      const Eigen::Vector2d normal = (left(rng) ? 1.0 : -1.0) * Eigen::Vector2d(-dir.y(), dir.x());
      const Eigen::Vector2d xy = xy0 + off(rng) * normal;
      const double r = sc.random_obstacle_radius_m;
      const Eigen::Vector2d pass = xy - normal * (r + kBodyRadiusM + 0.1);
      // Room to pass on one side, away from start and goal, apart from other obstacles.
      if (bare_grid.Clearance(xy) < r + 0.05 || bare_grid.Clearance(pass) < kBodyRadiusM + 0.1 ||
          (xy - p.start_m).norm() < 3.0 || (xy - p.goal_m).norm() < 3.0 || length < 8.0) {
        continue;
      }
      bool near = false;
      for (const worlds::ObstacleSpec& o : p.obstacles) near |= (o.xy_m - xy).norm() < 4.0;
      if (near) continue;
      ScenarioObstacle o;
      o.shape = "cylinder";
      o.radius_m = r;
      place(o, xy, 0.0, "obstacles.random");
      ++placed;
    }
  }
  for (const worlds::ObstacleSpec& o : p.obstacles) {
    char b[160];
    std::snprintf(b, sizeof(b), "|ob:%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", static_cast<int>(o.shape), o.xy_m.x(), o.xy_m.y(),
                  o.yaw_rad, o.half_size_m.x(), o.half_size_m.y(), o.half_size_m.z());
    key += b;
  }
  bopts.obstacles = p.obstacles;
  const worlds::BuildingModel building = p.truth ? worlds::BuildingModel::FromTruth(*p.truth, bopts)
                                                 : worlds::BuildingModel::FromPlanImage(sc.plan_image, sc.annotations,
                                                                                        sc.scale_m_per_px, bopts);
  p.grid = std::make_unique<GridTools>(worlds::MakeOccupancyGrid(building, gopts));
  // World folder from the cache, or built into it (a temp folder renamed into place: concurrent runs
  // building the same world do not see half-written folders).
  const std::filesystem::path dir = cache_dir / Hex64(key);
  p.world_xml = dir / "world" / "world.xml";
  if (std::filesystem::exists(p.world_xml)) {
    p.cached = true;
  } else {
    wf::EnsureWritableDirectory(cache_dir);
    const std::filesystem::path tmp = cache_dir / (Hex64(key) + ".tmp." + std::to_string(::getpid()));
    std::filesystem::remove_all(tmp);
    WorldOutputOptions wopts;
    wopts.building = bopts;
    WriteWorldFolder(building, tmp / "world", wopts);
    wf::WriteFileAtomically(tmp / "key.txt", key + "\n");
    std::error_code ec;
    std::filesystem::rename(tmp, dir, ec);
    if (ec) std::filesystem::remove_all(tmp);  // another process won the race
  }
  return p;
}

}  // namespace

std::filesystem::path DefaultCacheDir() {
  if (const char* d = std::getenv("WAYFINDER_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "wayfinder" / "worlds";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "wayfinder" / "worlds";
  return std::filesystem::temp_directory_path() / "wayfinder_worlds";
}

namespace {

// What a run writes into its folder: deleted before a new run writes there, so that no file of an
// earlier run sits beside the new ones. Nothing else in the folder is touched.
constexpr const char* kRunOutputs[] = {"metrics.json", "trajectory.csv", "events.log", "trajectory.png", "report.html",
                                       "plan.png",     "schema.json",    "voice",      "frames",         "tum",
                                       "fakenect"};

void RemovePreviousOutputs(const std::filesystem::path& dir) {
  for (const char* name : kRunOutputs) {
    std::error_code ec;
    std::filesystem::remove_all(dir / name, ec);
    if (ec) throw wf::InputError((dir / name).string() + ": an earlier run's output cannot be removed (" + ec.message() + ")");
  }
}

bool Interrupted(const RunOptions& ro) { return ro.interrupt && ro.interrupt->load(); }

std::string InterruptName(const RunOptions& ro) {
  const int sig = ro.interrupt_signal ? ro.interrupt_signal->load() : 0;
  return sig > 0 ? std::string("SIG") + sigabbrev_np(sig) : "an interrupt";
}

Metrics RunPrepared(const Scenario& sc, const RunOptions& ro, const Prepared& p, int width, int height,
                    Clock::time_point wall_start);

}  // namespace

worlds::PlanGeneratorOptions PlanOptionsFor(const Scenario& sc) {
  worlds::PlanGeneratorOptions g;
  g.seed = sc.world_seed;
  g.layout = sc.layout;
  g.rooms = sc.rooms;
  g.wall_style = sc.style;
  g.snapshot = false;  // the registration is that of the clean plan
  g.scale_m_per_px = sc.scale_m_per_px;
  g.symmetric = sc.symmetric;
  g.blank_corridor_m = sc.blank_corridor_m;
  g.Validate();
  return g;
}

Metrics RunScenario(const Scenario& sc, const RunOptions& ro) {
  const auto wall_start = Clock::now();
  WF_DEMAND(!ro.out_dir.empty());
  // Checked here, before any work, for the sensor size the run will use (the scenario's or an override).
  const int width = ro.width.value_or(sc.width), height = ro.height.value_or(sc.height);
  if (sc.save_frames == "fakenect" && (width != 640 || height != 480)) {
    throw wf::InputError(sc.file.string() + ": save_frames: fakenect records 640x480 frames only (sensors are " +
                         std::to_string(width) + "x" + std::to_string(height) + ")");
  }
  // One run per folder; bad input found while preparing leaves an earlier run's files as they were.
  const wf::FolderLock lock(ro.out_dir);
  if (ro.progress) ro.progress("preparing world");
  const Prepared p = Prepare(sc, ro.cache_dir.empty() ? DefaultCacheDir() : ro.cache_dir);
  RemovePreviousOutputs(ro.out_dir);
  try {
    return RunPrepared(sc, ro, p, width, height, wall_start);
  } catch (const std::exception& e) {
    // A run that failed part-way says so in its folder: metrics.json marked incomplete, with the error.
    Metrics m;
    m.scenario = sc.name;
    m.seed = sc.seed;
    m.outcome = "error";
    m.completed = false;
    m.failed_criteria.push_back(std::string("error: ") + e.what());
    m.wall_time_s = duration<double>(Clock::now() - wall_start).count();
    std::ofstream(ro.out_dir / "events.log", std::ios::app) << "   error                  " << e.what() << "\n";
    WriteMetrics(ro.out_dir / "metrics.json", m);
    throw;
  }
}

namespace {

Eigen::Isometry3d Lift(const Eigen::Isometry2d& T) {
  Eigen::Isometry3d L = Eigen::Isometry3d::Identity();
  L.linear().topLeftCorner<2, 2>() = T.linear();
  L.translation().head<2>() = T.translation();
  return L;
}

// The harness's map from the stack's plan metres to the world the simulator built from the plan
// (PlanTruth::PixelToWorld, or the same rule at the scenario's scale for a plan without truth).
Eigen::Isometry2d WorldFromStack(const Prepared& p, const navstack::PlanRegistration& stack) {
  const navstack::PlanRegistration built = navstack::PlanRegistration::PlanMetres(p.scale_m_per_px, p.image_height);
  auto world = [&](const Eigen::Vector2d& px) -> Eigen::Vector2d {
    return p.truth ? p.truth->PixelToWorld(px) : built.ToWorld(px);
  };
  const Eigen::Vector2d a(0, 0), b(100, 0), c(0, 100);
  Eigen::Matrix2d S, W;
  S << stack.ToWorld(b) - stack.ToWorld(a), stack.ToWorld(c) - stack.ToWorld(a);
  W << world(b) - world(a), world(c) - world(a);
  const Eigen::Matrix2d L = W * S.inverse();
  // The stack's scale is the scenario's: the map is a rigid motion.
  WF_DEMAND((L.transpose() * L - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && L.determinant() > 0);
  Eigen::Isometry2d T = Eigen::Isometry2d::Identity();
  T.linear() = L;
  T.translation() = world(a) - L * stack.ToWorld(a);
  return T;
}

// The simulator's pose sensor in the stack's plan metres (mode oracle).
class StackFramePoseSensor : public navstack::PoseSensor {
 public:
  StackFramePoseSensor(const navstack::PoseSensor& inner, const Eigen::Isometry2d& T_stack_world)
      : inner_(inner), T_(T_stack_world) {}
  navstack::PoseReading Read() const override {
    navstack::PoseReading r = inner_.Read();
    r.position_m = T_ * r.position_m;
    r.heading_rad = navstack::WrapAngle(r.heading_rad + Eigen::Rotation2Dd(T_.linear()).angle());
    r.T_world_waist_camera = Lift(T_) * r.T_world_waist_camera;
    return r;
  }
  std::string name() const override { return inner_.name() + " (in plan metres)"; }

 private:
  const navstack::PoseSensor& inner_;
  Eigen::Isometry2d T_;
};

Metrics RunPrepared(const Scenario& sc, const RunOptions& ro, const Prepared& p, int width, int height,
                    Clock::time_point wall_start) {
  auto say = [&](const std::string& s) { if (ro.progress) ro.progress(s); };
  sensors::WriteImageAtomically(ro.out_dir / "plan.png", p.plan_image);

  Metrics m;
  m.scenario = sc.name;
  m.seed = sc.seed;
  m.width = width;
  m.height = height;
  m.rate_hz = sc.rate_hz;
  m.localization_mode = sc.localization;
  m.sensor_model = sc.sensor_model;
  m.recording = sc.save_frames;
  // The stack's frame: plan metres, from the plan's scale (the user's input) and the image alone. The
  // harness scores it in the world through T_world_stack, which the stack never sees: the world was
  // built from the plan by PlanTruth::PixelToWorld.
  const navstack::PlanRegistration registration =
      navstack::PlanRegistration::PlanMetres(p.scale_m_per_px, p.plan_image.rows);
  const Eigen::Isometry2d T_world_stack = WorldFromStack(p, registration);
  const Eigen::Isometry2d T_stack_world = T_world_stack.inverse();
  const double world_from_stack_rad = Eigen::Rotation2Dd(T_world_stack.linear()).angle();
  m.registration = "the stack's own: " + registration.description + " (the scenario's truth maps it to the world "
                   "only to score it)";

  std::ofstream events(ro.out_dir / "events.log");
  auto log = [&](double t_s, const std::string& what, const std::string& text) {
    char b[64];
    std::snprintf(b, sizeof(b), "%9.3f s  %-22s ", t_s, what.c_str());
    events << b << text << "\n";
    events.flush();
  };
  log(0, "world", p.world_source + (p.cached ? " (cached: " : " (built: ") + p.world_xml.string() + ")");
  log(0, "localization",
      sc.localization == "vo"
          ? "mode vo: visual odometry (ours) on the waist RGB-D stream alone, started from the true start pose"
      : sc.localization == "vo+plan"
          ? "mode vo+plan: visual odometry (ours) from the true start pose, corrected by matching the waist depth's "
            "wall-height points against the parsed plan image's walls (branch and bound), in plan metres"
      : sc.localization == "full"
          ? "mode full: visual odometry (ours) from where the walker's start label puts them (within metres, heading "
            "unknown), corrected by matching the waist depth's wall-height points against the parsed plan image's "
            "walls and by the door signs the head camera reads (placed beside the parsed plan's doors), in plan "
            "metres: nothing of the simulator's truth"
          : "mode oracle: the stack reads the walker's true pose from the sim pose sensor (in plan metres)");
  log(0, "registration", m.registration);

  // The stack parses the plan image into its own schema.
  say("parsing the plan");
  navstack::PlanParseOptions popts;
  popts.scale_m_per_px = p.scale_m_per_px;
  navstack::PlanParser parser(popts);
  const navstack::PlanParse parse = parser.Parse(p.plan_image);
  const navstack::Schema& schema = parse.schema;
  navstack::WriteSchema(ro.out_dir / "schema.json", schema);
  log(0, "plan_parsed", std::to_string(schema.rooms().size()) + " rooms, " + std::to_string(schema.landmarks().size()) +
                             " landmarks, " + std::to_string(schema.nodes().size()) + " graph nodes in " +
                             std::to_string(static_cast<int>(parse.timings.total.count())) + " ms");

  // The stack's start label: the scenario's, or the nearest labelled node of its own schema (what the
  // walker can say of where they stand).
  const Eigen::Vector2d start_stack_m = T_stack_world * p.start_m;
  std::string from = sc.start_label;
  if (from.empty()) {
    double best = 1e18;
    for (const navstack::SchemaNode& n : schema.nodes()) {
      if (n.label.empty() || (n.kind != navstack::NodeKind::kRoom && n.kind != navstack::NodeKind::kLandmark)) continue;
      const double d = (registration.ToWorld(n.px) - start_stack_m).norm();
      if (d < best) { best = d; from = n.label; }
    }
  }

  // The world and the walker.
  say("loading world");
  sim::AvatarOptions aopts;
  aopts.camera_width = m.width;
  aopts.camera_height = m.height;
  sim::MjModelPtr model = sim::LoadWorldWithAvatar(p.world_xml, aopts);
  model->opt.timestep = std::min<double>(model->opt.timestep, 0.005);
  sim::MjDataPtr data = sim::MakeData(*model);
  belt_model::BeltGeometry geometry;
  belt_model::UserProfile profile;
  profile.single_motor_sigma_deg = sc.perception_sigma_deg;
  profile.funnelled_sigma_deg = 1.5 * sc.perception_sigma_deg;
  profile.reaction_latency_s = sc.latency_s;
  profile.latency_jitter_s = sc.latency_jitter_s;
  profile.miss_probability = sc.miss_probability;
  profile.walking_speed_mps = sc.speed_mps;
  profile.cane = sc.cane;
  profile.turn_on_spot_deg_s = sc.turn_rate_deg_s;
  profile.starts_walking = true;  // a silent belt means "on course": the person sets off ahead
  profile.Validate();
  sim::Avatar avatar(*model, *data, aopts, geometry, profile, sc.seed, {p.start_m, p.start_heading_rad});
  mj_forward(model.get(), data.get());
  sim::SimBelt belt(avatar);
  sim::SimPoseSensor world_pose_sensor(avatar);
  const StackFramePoseSensor pose_sensor(world_pose_sensor, T_stack_world);
  // The stack's localisation: the sim's truth (oracle), or visual odometry started from the true start, alone (vo)
  // or corrected by plan matching (vo+plan).
  std::unique_ptr<navstack::Localizer> localizer;
  navstack::PlanLocalizer* plan_localizer = nullptr;  // modes vo+plan and full
  if (sc.localization == "vo" || sc.localization == "vo+plan" || sc.localization == "full") {
    // The odometry tracks the waist camera; the walker is where the mount puts the body.
    const sim::AvatarPose start = avatar.pose();
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = Eigen::AngleAxisd(start.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_world_body.translation() << start.position_m.x(), start.position_m.y(), 0.0;
    const Eigen::Isometry3d T_body_camera = T_world_body.inverse() * start.T_world_waist_camera;
    // Where the odometry starts, in the stack's plan metres. Modes vo and vo+plan measure the
    // odometry from the true start pose; full starts where the walker's label puts them, facing
    // east (the prior says the heading is unknown).
    navstack::PlanLocalizerOptions plan_options;
    Eigen::Isometry3d T_stack_camera_start = Lift(T_stack_world) * start.T_world_waist_camera;
    if (sc.localization == "full") {
      const std::optional<Eigen::Vector2d> place_px =
          navstack::StartPlacePx(schema, from, registration.T_world_plan.inverse() * start_stack_m);
      if (place_px) {
        const Eigen::Vector2d place = registration.ToWorld(*place_px);
        Eigen::Isometry3d T_stack_body = Eigen::Isometry3d::Identity();
        T_stack_body.translation() << place.x(), place.y(), 0.0;
        T_stack_camera_start = T_stack_body * T_body_camera;
        plan_options.start_sd_m = kLabelStartSdM;
        plan_options.start_sd_rad = M_PI;
        char b[200];
        std::snprintf(b, sizeof(b),
                      "\"%s\" at (%.2f, %.2f) plan metres, sd %.1f m, heading unknown (the true start is %.2f m "
                      "from it)",
                      from.c_str(), place.x(), place.y(), kLabelStartSdM, (place - start_stack_m).norm());
        log(0, "start_prior", b);
        // Finding the walker from the label is scored as a recovery (from the start) of its own.
        Recovery r;
        r.kind = "start";
        m.recoveries.push_back(r);
      } else {
        log(0, "start_prior", "\"" + from + "\" is not on the parsed plan (the run ends there)");
      }
    }
    std::unique_ptr<navstack::Localizer> vo = std::make_unique<navstack::VoLocalizer>(
        navstack::CreateVisualOdometry(navstack::VoMethod::kWayfinder), T_stack_camera_start);
    if (sc.localization == "vo+plan" || sc.localization == "full") {
      // The map: the plan image's dark ink, the parser's text boxes erased, at the plan's scale.
      std::vector<std::vector<cv::Point2d>> boxes;
      for (const navstack::TextRead& r : parse.texts) boxes.push_back(r.box_px);
      auto plan = std::make_unique<navstack::PlanLocalizer>(
          std::move(vo), T_body_camera, navstack::WallMaskFromPlan(p.plan_image, boxes),
          p.scale_m_per_px, registration.T_world_plan, plan_options, log);
      plan_localizer = plan.get();
      if (sc.localization == "full") {
        // Door signs beside the parsed plan's doors, the head camera where the avatar carries it.
        navstack::SignLandmarkOptions lo;
        lo.camera_height_m = aopts.head_camera_height_m;
        plan->SetSignLandmarks(navstack::SignLandmarksFromSchema(schema, registration), lo);
        log(0, "sign_landmarks", std::to_string(plan->sign_landmarks().size()) + " door signs from the parsed plan");
      }
      vo = std::move(plan);
    }
    localizer = std::make_unique<navstack::MountedCameraLocalizer>(std::move(vo), T_body_camera);
  } else {
    localizer = std::make_unique<navstack::OracleLocalizer>(pose_sensor);
  }
  belt_model::CuePolicyOptions copts;
  copts.encoding = sc.belt_policy == "funnelled" ? belt_model::CueEncoding::kFunnelled : belt_model::CueEncoding::kNearestMotor;
  copts.deadband_deg = sc.deadband_deg;
  copts.min_on_time_s = sc.min_on_time_s;
  copts.update_rate_hz = sc.update_rate_hz;
  copts.hysteresis_deg = sc.hysteresis_deg;
  copts.smoothing_s = sc.smoothing_s;
  copts.proportional_intensity = sc.proportional_intensity;
  belt_model::CuePolicy policy(geometry, copts);
  sim::RenderOptions render;
  render.width = m.width;
  render.height = m.height;
  sim::EglOptions egl;
  egl.log_choice = false;
  auto renderer = sim::RgbdRenderer::Create(*model, render, egl);
  // The waist stream: the renderer, then the sensor model, then the recorder (what the stack sees is
  // what is saved).
  std::unique_ptr<sensors::RgbdSource> waist = std::make_unique<AvatarWaistSource>(*renderer, *data, avatar);
  if (sc.sensor_model == "kinect_v1") {
    sensors::KinectModelOptions kopts;
    if (sc.near_mode) kopts.min_range_m = 0.5;
    waist = std::make_unique<sensors::KinectModelSource>(std::move(waist), kopts, std::mt19937(sc.seed));
  }
  if (std::any_of(sc.faults.begin(), sc.faults.end(), [](const ScenarioFault& f) { return f.kind == "blackout"; })) {
    waist = std::make_unique<BlackoutSource>(std::move(waist), sc.faults);
  }
  RecordingSource* recorder = nullptr;
  if (sc.save_frames != "off") {
    const std::filesystem::path dir = ro.out_dir / (sc.save_frames == "png" ? "frames" : sc.save_frames);
    auto r = std::make_unique<RecordingSource>(std::move(waist), sc.save_frames, dir);
    recorder = r.get();
    waist = std::move(r);
  }
  sensors::RgbdSource& source = *waist;
  // The head camera, rendered only when the door-sign check asks; its own renderer unless the waist
  // renders at the same size.
  std::optional<navstack::DoorSignCheck> signs;
  std::unique_ptr<sim::RgbdRenderer> head_renderer_owned;
  sim::RgbdRenderer* head_renderer = nullptr;
  m.head_camera = sc.head_camera;
  std::unique_ptr<navstack::DoorSignReader> sign_reader;  // one reader for the check and the landmarks
  if (sc.head_camera) {
    signs.emplace();
    // Lines of text with no plate around them have no plate height to range them by: neither the check
    // nor the landmarks use them, so the reader spends no OCR on them.
    navstack::DoorSignReaderOptions ro_reader = navstack::DoorSignCheckOptions{}.reader;
    ro_reader.max_text_lines = 0;
    sign_reader = std::make_unique<navstack::DoorSignReader>(ro_reader);
    m.head_width = kHeadWidth;
    m.head_height = kHeadHeight;
    if (m.width == kHeadWidth && m.height == kHeadHeight) {
      head_renderer = renderer.get();
    } else {
      sim::RenderOptions head = render;
      head.width = kHeadWidth;
      head.height = kHeadHeight;
      head_renderer_owned = sim::RgbdRenderer::Create(*model, head, egl);
      head_renderer = head_renderer_owned.get();
    }
  }
  EspeakSpeech speech(ro.out_dir / "voice", ro.voice);
  if (!speech.error().empty()) log(0, "voice", speech.error() + ": messages are logged without audio");
  navstack::NavigatorOptions nopts;
  nopts.guidance.body_radius_m = kBodyRadiusM;
  navstack::Navigator nav(schema, registration, source, *localizer, belt, policy, speech, nopts);

  auto flush_events = [&]() {
    for (const navstack::TimedEvent& e : nav.TakeEvents()) {
      log(Seconds(e.time), navstack::OutcomeName(e.event.outcome), e.event.message);
    }
  };

  std::ofstream csv(ro.out_dir / "trajectory.csv");
  csv << "t_s,true_x_m,true_y_m,true_heading_deg,est_x_m,est_y_m,est_heading_deg,cue,cue_heading_deg,"
         "perceived_heading_deg,walking,goal_index,obstacles_in_way,clearance_m,route_distance_m\n";

  std::vector<std::string> schema_labels;
  for (const navstack::SchemaRoom& r : schema.rooms()) schema_labels.push_back(r.label);
  for (const navstack::SchemaLandmark& l : schema.landmarks()) schema_labels.push_back(l.label);
  const bool start_parsed = schema.FindNode(from) >= 0, goal_parsed = schema.FindNode(sc.goal) >= 0;
  std::vector<ReportSample> samples;
  std::vector<Eigen::Vector2d> walked;
  std::vector<double> loc_err, loc_head_err, route_dist;
  double loc_err_outside = 0;  // the largest position error outside every fault's recovery
  double walked_m = 0;         // the path walked (a kidnap's carry is not walked)
  std::vector<Eigen::Vector2d> route_m, route_line;
  std::vector<std::string> goal_names;
  double min_clear = 1e9;
  bool arrived_at = false;
  double arrival_s = -1;
  nanoseconds stop_at{-1};
  bool interrupted = false, time_limit = false;
  std::string stalled;  // why simulated time stopped advancing

  if (!start_parsed || !goal_parsed) {
    // An honest failure: the stack did not read the label from the plan. It says so.
    const std::string& missing = !start_parsed ? from : sc.goal;
    const std::string msg = "the plan parser did not read \"" + missing + "\" (closest it read: " +
                            Closest(schema_labels, missing) + ")";
    m.outcome = "label_not_parsed";
    speech.Say(navstack::Announce(navstack::Outcome::kNoRoute, "I could not find " + missing + " on the plan.").message,
               nanoseconds{0});
    log(0, "label_not_parsed", msg);
    log(0, "voice", speech.messages().back().text);
    m.completed = true;
  } else {
    // Oracle localisation: where the pose sensor puts the walker picks among same-named start nodes.
    const navstack::Route& route = nav.Start(from, sc.goal, avatar.time(), pose_sensor.Read().position_m);
    flush_events();
    for (const navstack::GuidanceGoal& g : nav.goals_m()) {
      route_m.push_back(T_world_stack * g.position_m);  // the world's, to score and draw
      goal_names.push_back(g.what);
      log(0, "instant_goal", g.what + " at (" + std::to_string(g.position_m.x()).substr(0, 6) + ", " +
                                 std::to_string(g.position_m.y()).substr(0, 6) + ")");
    }
    // The planned route as walked: from the start point through the instant goals.
    route_line.push_back(p.start_m);
    route_line.insert(route_line.end(), route_m.begin(), route_m.end());
    for (const navstack::PassedLandmark& l : route.landmarks) log(0, "route_landmark", l.kind + " " + l.label);
    m.instant_goals = static_cast<int>(route.goals.size());
    if (!route.ok()) {
      m.outcome = "no_route";
      m.completed = true;
    } else {
      // The loop.
      say("running");
      const nanoseconds period = std::chrono::duration_cast<nanoseconds>(duration<double>(1.0 / sc.rate_hz));
      const nanoseconds limit = std::chrono::duration_cast<nanoseconds>(
          duration<double>(std::min(sc.time_limit_s, ro.max_sim_s.value_or(1e9))));
      size_t seen_touches = 0, logged_contacts = 0;
      int last_progress_s = -1;
      std::vector<bool> fired(sc.faults.size(), false);
      bool kidnapped_now = false;  // a kidnap moved the walker before this frame
      bool was_wrong = false;      // the last frame's cue was confidently wrong
      while (true) {
        const nanoseconds now = avatar.time();
        if (Interrupted(ro)) { interrupted = true; break; }
        if (now >= limit) { time_limit = true; break; }
        if (stop_at.count() >= 0 && now >= stop_at) break;
        // Faults, unknown to the stack, before the frame is taken.
        kidnapped_now = false;
        for (size_t i = 0; i < sc.faults.size(); ++i) {
          const ScenarioFault& f = sc.faults[i];
          if (fired[i] || !(f.after_m ? walked_m >= *f.after_m : Seconds(now) >= f.at_s - 1e-9)) continue;
          fired[i] = true;
          Recovery r;
          r.kind = f.kind;
          r.at_s = f.after_m ? Seconds(now) : f.at_s;
          r.end_s = r.at_s + f.duration_s;
          if (f.kind == "kidnap") {
            const Eigen::Vector2d from = avatar.pose().position_m;
            avatar.MoveTo(f.to_m);
            kidnapped_now = true;
            log(Seconds(now), "fault", "kidnap: the walker is moved from " + Point(from) + " to " + Point(f.to_m) +
                                           " (the stack is not told)");
          } else {
            char b[96];
            std::snprintf(b, sizeof(b), "blackout: the cameras see nothing for %.1f s", f.duration_s);
            log(Seconds(now), "fault", b);
          }
          m.recoveries.push_back(r);
        }
        std::optional<navstack::NavigatorStep> step = nav.Step();
        if (!step) break;
        flush_events();
        if (signs) {
          // Door signs: a head frame of this very sim state when the check asks, its verdict spoken.
          const navstack::SignCheckStep ask = signs->Update(step->estimate, nav.goals_m(), step->guidance.goal_index, now);
          std::vector<navstack::SignEvent> verdicts;
          if (ask.event) verdicts.push_back(*ask.event);
          // Mode full: the door signs as landmarks want frames where a sign could be in view.
          const bool landmarks_want = plan_localizer && plan_localizer->WantsHeadFrame(Seconds(now));
          if (ask.wants_frame || landmarks_want) {
            const auto t_head = Clock::now();
            sensors::RgbdFrame head = head_renderer->RenderCamera(*data, avatar.head_camera_id());
            if (InBlackout(sc.faults, now)) head.rgb.setTo(cv::Scalar::all(0));
            m.stages.head_camera_s += duration<double>(Clock::now() - t_head).count();
            ++m.head_frames;
            const auto t_read = Clock::now();
            const std::vector<navstack::SignReading> readings = sign_reader->Read(head.rgb);
            m.stages.sign_reading_s += duration<double>(Clock::now() - t_read).count();
            if (ask.wants_frame) {
              if (auto v = signs->Consume(readings, head.intrinsics, step->estimate, now)) verdicts.push_back(*v);
              std::string seen;
              for (const navstack::DoorSignCheck::PlateSeen& ps : signs->last_plates()) {
                char b[128];
                std::snprintf(b, sizeof(b), "%s\"%s\" (confidence %.0f, %.1f m from the door, %.1f m high)",
                              seen.empty() ? "" : ", ", ps.reading.text.c_str(), ps.reading.confidence, ps.from_door_m,
                              ps.height_m);
                seen += b;
              }
              const std::string& goal_what = nav.goals_m()[step->guidance.goal_index].what;
              log(Seconds(now), "head_frame", goal_what + ": " + (seen.empty() ? "no sign read" : "read " + seen));
            } else {
              std::string seen;
              for (const navstack::SignReading& r : readings) {
                if (!seen.empty()) seen += ", ";
                seen += "\"" + r.text + "\"";
              }
              log(Seconds(now), "head_frame", "landmarks: " + (seen.empty() ? std::string("no sign read") : "read " + seen));
            }
            if (plan_localizer && !plan_localizer->sign_landmarks().empty()) {
              std::vector<navstack::SignSighting> sightings;
              for (const navstack::SignReading& r : readings) {
                if (auto sg = navstack::SightSign(r, head.intrinsics, plan_localizer->sign_options())) {
                  sightings.push_back(*sg);
                }
              }
              plan_localizer->ObserveSigns(sightings, Seconds(now));
            }
            if (sc.save_frames == "png") {
              char name[40];
              std::snprintf(name, sizeof(name), "head_%06d_rgb.png", m.frames);
              sensors::WriteRgbPng(ro.out_dir / "frames" / name, head.rgb);
            }
          }
          for (const navstack::SignEvent& v : verdicts) {
            if (v.outcome == navstack::SignOutcome::kSignMismatch) ++m.door_sign_mismatches;
            speech.Say(v.message, now);
            log(Seconds(now), navstack::SignOutcomeName(v.outcome), v.message);
          }
        }
        belt.Poll(now);
        const sim::AvatarPose truth = avatar.pose();
        // Per-frame truth-side measures, the stack's estimate and cue mapped into the world.
        const Eigen::Vector2d est_m = T_world_stack * step->estimate.position_m;
        const double est_heading = navstack::WrapAngle(step->estimate.heading_rad + world_from_stack_rad);
        const double cue_heading = navstack::WrapAngle(step->guidance.cue_heading_rad + world_from_stack_rad);
        const double le = (est_m - truth.position_m).norm();
        loc_err.push_back(le);
        if (!walked.empty() && !kidnapped_now) walked_m += (truth.position_m - walked.back()).norm();
        // Recovery from each fault: the pose back within kRecoveredM of the truth, and held there 1 s.
        bool in_recovery = false;
        for (Recovery& r : m.recoveries) {
          if (r.recovered) continue;
          in_recovery = true;
          if (Seconds(now) < r.end_s) continue;
          if (r.end_walked_m < 0) r.end_walked_m = walked_m;
          if (le > kRecoveredM) {
            r.good_since_s = -1;
          } else if (r.good_since_s < 0) {
            r.good_since_s = Seconds(now);
            r.good_walked_m = walked_m;
          } else if (Seconds(now) - r.good_since_s >= 1.0) {
            r.recovered = true;
            r.seconds = r.good_since_s - r.end_s;
            r.metres = r.good_walked_m - r.end_walked_m;
            char b[160];
            std::snprintf(b, sizeof(b), "%s at %.1f s: the pose is back within %.1f m %.1f s and %.1f m walked after it",
                          r.kind.c_str(), r.at_s, kRecoveredM, r.seconds, r.metres);
            log(r.good_since_s, "recovered", b);
          }
        }
        if (!in_recovery) loc_err_outside = std::max(loc_err_outside, le);
        // Confident wrong guidance: a cue sent as from a sure pose (guidance cues only then) that points the walker more
        // than 45 degrees off where the same guidance would point them from their true pose (the cue's own
        // offset from the line to its goal kept: a wide turn cue is not wrong).
        bool is_wrong = false;
        if (step->guidance.uncertain || step->guidance.unsure || step->guidance.request.stop) {
          if (step->guidance.uncertain) m.uncertain_s += 1.0 / sc.rate_hz;
        } else {  // guidance cued: it took the pose as sure (by confidence or by its covariance)
          const Eigen::Vector2d g = T_world_stack * step->guidance.goal_m;
          const Eigen::Vector2d to_est = g - est_m, to_true = g - truth.position_m;
          if (to_est.norm() > 1.0 && to_true.norm() > 1.0) {
            const double cue = cue_heading;
            const double offset = navstack::WrapAngle(cue - std::atan2(to_est.y(), to_est.x()));
            const double sent = cue + navstack::WrapAngle(truth.heading_rad - est_heading);
            const double right = std::atan2(to_true.y(), to_true.x()) + offset;
            const double wrong = std::abs(navstack::WrapAngle(sent - right));
            if (wrong > 45 * kDeg) {
              m.confident_wrong_guidance_s += 1.0 / sc.rate_hz;
              if (!was_wrong) {
                char b[200];
                std::snprintf(b, sizeof(b),
                              "a cue from a sure pose points %.0f deg off the true way (pose %.2f m, %.0f deg off)",
                              wrong / kDeg, (est_m - truth.position_m).norm(),
                              std::abs(navstack::WrapAngle(est_heading - truth.heading_rad)) / kDeg);
                log(Seconds(now), "confident_wrong", b);
              }
              is_wrong = true;
            }
          }
        }
        was_wrong = is_wrong;
        loc_head_err.push_back(std::abs(navstack::WrapAngle(est_heading - truth.heading_rad)) / kDeg);
        const double clear = p.grid->Clearance(truth.position_m) - kBodyRadiusM;
        min_clear = std::min(min_clear, clear);
        const double rd = DistanceToPolyline(route_line, truth.position_m);
        route_dist.push_back(rd);
        walked.push_back(truth.position_m);
        const double t_s = Seconds(now);
        samples.push_back({t_s, truth.position_m, rd, navstack::WrapAngle(cue_heading - truth.heading_rad) / kDeg,
                           est_m, step->estimate.valid, le, step->estimate.confidence,
                           step->guidance.uncertain});
        char line[512];
        std::snprintf(line, sizeof(line), "%.4f,%.4f,%.4f,%.2f,%.4f,%.4f,%.2f,%s,%.2f,%.2f,%d,%d,%d,%.3f,%.3f\n", t_s,
                      truth.position_m.x(), truth.position_m.y(), truth.heading_rad / kDeg, est_m.x(), est_m.y(),
                      est_heading / kDeg, CueName(step->command).c_str(), cue_heading / kDeg, avatar.perception().believed_heading_rad() / kDeg,
                      avatar.perception().walking() ? 1 : 0, step->guidance.goal_index, step->guidance.obstacles_in_way,
                      clear, rd);
        csv << line;
        m.stages.render_s += step->source_ms.count() / 1000;
        m.stages.localization_s += step->localization_ms.count() / 1000;
        m.stages.perception_s += step->perception_ms.count() / 1000;
        m.stages.prediction_s += step->prediction_ms.count() / 1000;
        m.stages.guidance_s += step->guidance_ms.count() / 1000;
        ++m.frames;
        if (nav.finished() && stop_at.count() < 0) {
          arrived_at = nav.arrived();
          if (arrived_at) arrival_s = t_s;
          stop_at = now + std::chrono::seconds(3);  // let the walker come to a halt
        }
        const auto t_phys = Clock::now();
        try {
          avatar.Advance(period);
        } catch (const sim::SimulationStalled& e) {
          stalled = e.what();
          break;
        }
        m.stages.physics_s += duration<double>(Clock::now() - t_phys).count();
        if (avatar.touches().size() > seen_touches) {
          // A new touch: it begins a contact event unless the body was not yet free for 0.5 s.
          seen_touches = avatar.touches().size();
          const std::vector<sim::ContactEvent> events = sim::MergeContacts(avatar.touches());
          for (; logged_contacts < events.size(); ++logged_contacts) {
            const sim::ContactEvent& c = events[logged_contacts];
            char b[200];
            std::snprintf(b, sizeof(b), "hit %s at (%.2f, %.2f), %.2f m/s into it", c.geom.c_str(), c.position_m.x(),
                          c.position_m.y(), c.speed_mps);
            log(Seconds(c.start), c.kind == sim::ContactKind::kObstacle ? "obstacle_collision" : "scrape", b);
          }
        }
        if (static_cast<int>(t_s) / 5 != last_progress_s) {
          last_progress_s = static_cast<int>(t_s) / 5;
          char b[128];
          std::snprintf(b, sizeof(b), "t = %.0f s, %.1f m to goal", t_s, (truth.position_m - p.goal_m).norm());
          say(b);
        }
      }
      if (interrupted) {
        m.outcome = "interrupted";
        log(Seconds(avatar.time()), "interrupted", "stopped by " + InterruptName(ro));
      } else if (!stalled.empty()) {
        m.outcome = "sim_stalled";
        log(Seconds(avatar.time()), "sim_stalled", stalled);
      }
      else if (time_limit) { m.outcome = "time_limit"; log(Seconds(avatar.time()), "time_limit", "the time limit was reached"); }
      else if (arrived_at) m.outcome = "arrived";
      else if (nav.outcome() == navstack::Outcome::kNoRoute) m.outcome = "no_route";
      else m.outcome = "cannot_continue";
      m.completed = !interrupted && !time_limit && stalled.empty();
    }
  }
  flush_events();
  if (recorder) recorder->Finish();
  if (plan_localizer) {
    const navstack::PlanLocalizerStats& st = plan_localizer->stats();
    m.plan_matches = st.matches;
    m.plan_matches_accepted = st.accepted;
    m.global_matches = st.global_matches;
    m.global_matches_accepted = st.global_accepted;
    m.sign_sightings = st.sign_sightings;
    m.sign_fixes = st.sign_fixes;
    m.sign_disagreements = st.sign_disagreements;
  }
  if (signs) {
    m.doors_met = signs->doors_met();
    m.doors_checked = signs->doors_checked();
    m.doors_matched = signs->doors_matched();
    m.door_signs_read = signs->signs_read();
  }

  // Metrics.
  m.sim_time_s = Seconds(avatar.time());
  m.path_length_m = walked_m;
  double optimal = 0;
  if (p.grid->Path(p.start_m, p.goal_m, kBodyRadiusM, 0.0, &optimal)) m.optimal_length_m = optimal;
  const Eigen::Vector2d final_xy = walked.empty() ? p.start_m : walked.back();
  m.final_goal_distance_m = (final_xy - p.goal_m).norm();
  m.success = m.outcome == "arrived" && m.final_goal_distance_m <= sc.goal_radius_m;
  m.time_to_goal_s = m.success ? arrival_s : -1;
  m.spl = m.success && m.optimal_length_m > 0 ? m.optimal_length_m / std::max(m.path_length_m, m.optimal_length_m) : 0;
  const std::vector<sim::ContactEvent> contacts = sim::MergeContacts(avatar.touches());
  for (const sim::ContactEvent& c : contacts) {
    (c.kind == sim::ContactKind::kObstacle ? m.obstacle_collisions : m.scrapes)++;
    m.contacts.push_back({sim::ContactKindName(c.kind), c.geom, Seconds(c.start), Seconds(c.end), c.position_m.x(),
                          c.position_m.y(), c.depth_m, c.speed_mps});
  }
  m.scrapes_per_100m = m.path_length_m > 0 ? 100.0 * m.scrapes / m.path_length_m : 0.0;
  m.min_clearance_m = walked.empty() ? 0 : min_clear;
  const MeanStdMax rd = Summarise(route_dist), le = Summarise(loc_err), he = Summarise(loc_head_err);
  m.route_distance_mean_m = rd.mean;
  m.route_distance_max_m = rd.max;
  m.loc_error_mean_m = le.mean; m.loc_error_std_m = le.std; m.loc_error_max_m = le.max;
  m.loc_error_outside_recovery_max_m = loc_err_outside;
  m.loc_heading_error_mean_deg = he.mean; m.loc_heading_error_std_deg = he.std; m.loc_heading_error_max_deg = he.max;
  m.belt_cue_changes = policy.changes();
  m.voice_messages = static_cast<int>(speech.messages().size());
  // Pass criteria: each checked one is listed with what was asked and what happened; a failed one is
  // also a line of failed_criteria made of the same words.
  const auto check = [&m](const std::string& name, const std::string& expected, const std::string& actual, bool ok) {
    m.criteria.push_back({name, expected, actual, ok});
    if (!ok) m.failed_criteria.push_back(name + ": " + actual + " (expected " + expected + ")");
  };
  const auto num = wf::FormatNumber;
  check("completed", "the run ends by itself", m.outcome, m.completed);
  if (sc.expect == "no_route") {
    // The stack cannot reach the goal either way: its graph has no path, or (a walled-up room has no
    // door) the parser does not list the room at all. Both are spoken "no route" outcomes.
    check("expect", "no_route or label_not_parsed", m.outcome, m.outcome == "no_route" || m.outcome == "label_not_parsed");
    check("stays_put", "<= 0.50 m walked toward an unreachable goal", num("%.2f m", m.path_length_m),
          m.path_length_m <= 0.5);
    check("spoken", ">= 1 message", std::to_string(m.voice_messages), m.voice_messages > 0);
  } else {
    check("pass.goal_radius_m", "arrived within " + num("%.2f m", sc.goal_radius_m),
          m.outcome + ", " + num("%.2f m", m.final_goal_distance_m) + " from the goal", m.success);
    check("pass.max_obstacle_collisions", "<= " + std::to_string(sc.max_obstacle_collisions),
          std::to_string(m.obstacle_collisions), m.obstacle_collisions <= sc.max_obstacle_collisions);
    check("pass.max_scrapes_per_100m", "<= " + num("%.1f", sc.max_scrapes_per_100m),
          num("%.1f", m.scrapes_per_100m) + " (" + std::to_string(m.scrapes) + " in " + num("%.1f m", m.path_length_m) + ")",
          m.scrapes_per_100m <= sc.max_scrapes_per_100m + 1e-9);
    if (m.success) {
      const double limit = sc.max_time_s.value_or(sc.time_limit_s);
      check(sc.max_time_s ? "pass.max_time_s" : "time_limit_s", "<= " + num("%.1f s", limit) + " to the goal",
            num("%.1f s", m.time_to_goal_s), m.time_to_goal_s <= limit);
    }
    if (!walked.empty() && sc.min_clearance_m) {
      check("pass.min_clearance_m", ">= " + num("%.2f m", *sc.min_clearance_m), num("%.2f m", m.min_clearance_m),
            m.min_clearance_m >= *sc.min_clearance_m);
    }
    for (const Recovery& r : m.recoveries) {
      if (!sc.max_recovery_s && !sc.max_recovery_m) break;
      if (r.kind == "start") continue;  // the limits are the faults'
      const std::string fault = r.kind + " at " + num("%.1f s", r.at_s);
      if (!r.recovered) {
        check(fault, "the pose back within " + num("%.1f m", kRecoveredM), "never", false);
        continue;
      }
      if (sc.max_recovery_s) {
        check("pass.max_recovery_s", fault + ": recovered within " + num("%.1f s", *sc.max_recovery_s),
              num("%.1f s", r.seconds), r.seconds <= *sc.max_recovery_s);
      }
      if (sc.max_recovery_m) {
        check("pass.max_recovery_m", fault + ": recovered within " + num("%.1f m", *sc.max_recovery_m) + " walked",
              num("%.1f m", r.metres), r.metres <= *sc.max_recovery_m);
      }
    }
    if (sc.max_confident_wrong_s) {
      check("pass.max_confident_wrong_s", "<= " + num("%.1f s", *sc.max_confident_wrong_s) + " of confident wrong guidance",
            num("%.1f s", m.confident_wrong_guidance_s), m.confident_wrong_guidance_s <= *sc.max_confident_wrong_s);
    }
  }
  m.passed = m.failed_criteria.empty();
  m.wall_time_s = duration<double>(Clock::now() - wall_start).count();
  const double loop_s = m.stages.render_s + m.stages.localization_s + m.stages.perception_s + m.stages.prediction_s +
                        m.stages.guidance_s + m.stages.physics_s + m.stages.head_camera_s + m.stages.sign_reading_s;
  m.real_time_factor = loop_s > 0 ? m.sim_time_s / loop_s : 0;
  m.stages.other_s = m.wall_time_s - loop_s;
  log(m.sim_time_s, "end", m.outcome + (m.passed ? ", pass" : ", FAIL"));
  events.close();
  csv.close();

  if (ro.report) {
    ReportInput in;
    in.plan_bgr = p.plan_image;
    in.scale_m_per_px = p.scale_m_per_px;
    in.image_height = p.image_height;
    in.route_m = route_m;
    in.goal_names = goal_names;
    for (const worlds::ObstacleSpec& o : p.obstacles) in.obstacles.push_back({ObstacleOutline(o)});
    in.start_m = p.start_m;
    in.goal_m = p.goal_m;
    in.goal_radius_m = sc.goal_radius_m;
    in.samples = samples;
    in.metrics = m;
    in.messages = speech.messages();
    in.events_log = wf::ReadWholeFile(ro.out_dir / "events.log");
    in.title = sc.name + ": " + (sc.start_label.empty() ? "start" : sc.start_label) + " to " + sc.goal;
    WriteTrajectoryPng(ro.out_dir / "trajectory.png", in);
    WriteReportHtml(ro.out_dir / "report.html", in, ro.out_dir / "trajectory.png");
  }
  WriteMetrics(ro.out_dir / "metrics.json", m);
  return m;
}

}  // namespace

std::string FormatSummary(const Metrics& m, const std::filesystem::path& out) {
  std::ostringstream s;
  char b[256];
  s << m.scenario << ": " << (m.passed ? "PASS" : "FAIL") << " (" << m.outcome << (m.completed ? "" : ", incomplete")
    << ")\n";
  for (const std::string& f : m.failed_criteria) s << "  failed: " << f << "\n";
  std::snprintf(b, sizeof(b), "  time to goal %s, sim %.1f s, path %.1f m (optimal %.1f m), SPL %.2f\n",
                m.time_to_goal_s < 0 ? "-" : (std::to_string(m.time_to_goal_s).substr(0, 5) + " s").c_str(), m.sim_time_s,
                m.path_length_m, m.optimal_length_m, m.spl);
  s << b;
  std::snprintf(b, sizeof(b),
                "  obstacle collisions %d, scrapes %d (%.1f per 100 m), min clearance %.2f m, route distance mean "
                "%.2f / max %.2f m\n",
                m.obstacle_collisions, m.scrapes, m.scrapes_per_100m, m.min_clearance_m, m.route_distance_mean_m,
                m.route_distance_max_m);
  s << b;
  std::snprintf(b, sizeof(b), "  localisation: %s (error %.2f m mean), belt cue changes %ld, voice messages %d\n",
                m.localization_mode.c_str(), m.loc_error_mean_m, m.belt_cue_changes, m.voice_messages);
  s << b;
  std::snprintf(b, sizeof(b), "  %d frames at %dx%d, %.0f Hz; wall %.1f s, real-time factor %.2fx\n", m.frames, m.width,
                m.height, m.rate_hz, m.wall_time_s, m.real_time_factor);
  s << b;
  if (m.head_camera) {
    const double n = std::max(1, m.head_frames);
    std::snprintf(b, sizeof(b),
                  "  door signs: %d doors met, %d looked at, %d read right, %d wrong; %d head frames at %dx%d "
                  "(%.0f ms render + %.0f ms OCR each)\n",
                  m.doors_met, m.doors_checked, m.doors_matched, m.door_sign_mismatches, m.head_frames, m.head_width,
                  m.head_height, 1000 * m.stages.head_camera_s / n, 1000 * m.stages.sign_reading_s / n);
    s << b;
  }
  s << "  report: " << (out / "report.html").string() << "\n";
  return s.str();
}

}  // namespace scenarios
