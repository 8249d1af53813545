#include "worlds/building.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/num.h"
#include "worlds/annotations.h"

namespace worlds {
namespace {

using wf::Num;

Eigen::Vector2d Perp(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from p to the centre-line segment of w and the arc-length parameter of the projection.
double DistanceToWall(const WallBox& w, const Eigen::Vector2d& p, double* s_out = nullptr) {
  const Eigen::Vector2d d = w.p1_m - w.p0_m;
  const double len = d.norm();
  if (len < 1e-12) return (p - w.p0_m).norm();
  const Eigen::Vector2d u = d / len;
  const double s = std::clamp((p - w.p0_m).dot(u), 0.0, len);
  if (s_out) *s_out = s;
  return (p - (w.p0_m + s * u)).norm();
}

int NearestWall(const std::vector<WallBox>& walls, const Eigen::Vector2d& p, double* dist) {
  int best = -1;
  double best_d = 1e300;
  for (size_t i = 0; i < walls.size(); ++i) {
    const double d = DistanceToWall(walls[i], p);
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  if (dist) *dist = best_d;
  return best;
}

// Thickness of the wall a door gap sits in: the nearest wall collinear with the gap (its jambs), so
// that a perpendicular partition ending near the door does not lend its thickness.
double JambThickness(const std::vector<WallBox>& walls, const Eigen::Vector2d& centre,
                     const Eigen::Vector2d& along, double fallback) {
  double best = 1e300, thickness = fallback;
  for (const WallBox& w : walls) {
    const Eigen::Vector2d d = w.p1_m - w.p0_m;
    if (d.norm() < 1e-9 || std::abs(Cross(d.normalized(), along)) > 0.01) continue;
    if (std::abs((centre - w.p0_m).dot(Perp(d.normalized()))) > 1e-3) continue;
    const double dist = DistanceToWall(w, centre);
    if (dist < best) best = dist, thickness = w.thickness_m;
  }
  if (best > 1e299) {
    double dist = 0;
    const int wi = NearestWall(walls, centre, &dist);
    if (wi >= 0) thickness = walls[wi].thickness_m;
  }
  return thickness;
}

// Merge with explicit tolerances (truth: exact; extracted walls: a couple of pixels).
std::vector<WallBox> Merge(std::vector<WallBox> walls, double offset_tol_m, double thickness_tol_m,
                           double gap_tol_m) {
  // Canonical direction: angle in [0, pi).
  struct Item {
    double angle, offset, s0, s1, thickness;
  };
  std::vector<Item> items;
  for (const WallBox& w : walls) {
    Eigen::Vector2d d = w.p1_m - w.p0_m;
    if (d.norm() < 1e-9) continue;
    d.normalize();
    if (d.y() < 0 || (std::abs(d.y()) < 1e-12 && d.x() < 0)) d = -d;
    double angle = std::atan2(d.y(), d.x());
    if (angle >= M_PI - 1e-9) angle -= M_PI;
    const Eigen::Vector2d n = Perp(d);
    const double offset = w.p0_m.dot(n);
    double s0 = w.p0_m.dot(d), s1 = w.p1_m.dot(d);
    if (s0 > s1) std::swap(s0, s1);
    items.push_back({angle, offset, s0, s1, w.thickness_m});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return std::tie(a.angle, a.offset, a.s0, a.s1, a.thickness) <
           std::tie(b.angle, b.offset, b.s0, b.s1, b.thickness);
  });
  constexpr double kAngleTol = 0.5 * M_PI / 180.0;
  std::vector<bool> used(items.size(), false);
  std::vector<WallBox> out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (used[i]) continue;
    used[i] = true;
    Item run = items[i];
    double weight = run.s1 - run.s0, offset_sum = run.offset * weight;
    // Grow the run until nothing more joins (items sorted, so a few passes suffice).
    for (bool grew = true; grew;) {
      grew = false;
      for (size_t j = i + 1; j < items.size(); ++j) {
        if (used[j]) continue;
        const Item& o = items[j];
        if (std::abs(o.angle - run.angle) > kAngleTol) continue;
        if (std::abs(o.offset - run.offset) > offset_tol_m) continue;
        if (std::abs(o.thickness - run.thickness) > thickness_tol_m) continue;
        if (o.s0 > run.s1 + gap_tol_m || o.s1 < run.s0 - gap_tol_m) continue;
        used[j] = true;
        grew = true;
        run.s0 = std::min(run.s0, o.s0);
        run.s1 = std::max(run.s1, o.s1);
        run.thickness = std::max(run.thickness, o.thickness);
        const double wj = o.s1 - o.s0;
        offset_sum += o.offset * wj;
        weight += wj;
        run.offset = offset_sum / std::max(weight, 1e-12);
      }
    }
    const Eigen::Vector2d d(std::cos(run.angle), std::sin(run.angle));
    const Eigen::Vector2d n = Perp(d);
    out.push_back({n * run.offset + d * run.s0, n * run.offset + d * run.s1, run.thickness});
  }
  return out;
}

// ---- Real plans: walls from pixels -------------------------------------------------------------

cv::Mat ReadPlanGray(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(path.string() + ": plan image not found");
  }
  cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw wf::InputError(path.string() + ": not an image OpenCV can read (PNG, JPEG, ...)");
  if (raw.depth() != CV_8U) raw.convertTo(raw, CV_8U, 1.0 / 257.0);
  cv::Mat gray;
  if (raw.channels() == 4) {
    // Composite on white: transparent pixels of a labelled PNG are paper, not ink.
    std::vector<cv::Mat> ch;
    cv::split(raw, ch);
    cv::Mat bgr, alpha;
    cv::merge(std::vector<cv::Mat>{ch[0], ch[1], ch[2]}, bgr);
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    ch[3].convertTo(alpha, CV_32F, 1.0 / 255.0);
    cv::Mat g32;
    gray.convertTo(g32, CV_32F);
    g32 = g32.mul(alpha) + 255.0f * (1.0f - alpha);
    g32.convertTo(gray, CV_8U);
  } else if (raw.channels() == 3) {
    cv::cvtColor(raw, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = raw;
  }
  if (gray.cols < 16 || gray.rows < 16) {
    throw wf::InputError(path.string() + ": image is " + std::to_string(gray.cols) + "x" +
                         std::to_string(gray.rows) + " pixels: too small for a floor plan");
  }
  return gray;
}

struct PixelRect {
  int x0, y0, x1, y1;  // inclusive
};

// Greedy decomposition of a mask of runs along x into rectangles at least `min_len` long.
std::vector<PixelRect> RowRectangles(cv::Mat mask, int min_len) {
  std::vector<PixelRect> rects;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<uchar>(y, x)) continue;
      int x1 = x;
      while (x1 + 1 < mask.cols && mask.at<uchar>(y, x1 + 1)) ++x1;
      int y1 = y;
      // Extend down while most of the run continues (anti-aliased edges wobble by a pixel).
      while (y1 + 1 < mask.rows) {
        const int count = cv::countNonZero(mask.row(y1 + 1).colRange(x, x1 + 1));
        if (count < 0.9 * (x1 - x + 1)) break;
        ++y1;
      }
      mask(cv::Rect(x, y, x1 - x + 1, y1 - y + 1)).setTo(0);
      if (x1 - x + 1 >= min_len && y1 - y + 1 >= 2) rects.push_back({x, y, x1, y1});
      x = x1;
    }
  }
  return rects;
}

// Dark ink -> wall mask: drop small components (text, symbols), close double lines into solid walls,
// then keep only straight runs at least min_wall_length_m long along x or y: door leaves (shorter
// than a wall run), swing arcs and hatching do not survive that opening, so door gaps stay open.
std::vector<WallBox> ExtractWalls(const cv::Mat& gray, double scale, const BuildingOptions& o,
                                  const std::string& name) {
  // Plans draw walls in grey as often as in black: everything clearly darker than the paper is ink.
  // The paper's level is the image's brightest common value (the 90th percentile).
  int hist[256] = {0};
  for (int y = 0; y < gray.rows; ++y) {
    const uchar* g = gray.ptr<uchar>(y);
    for (int x = 0; x < gray.cols; ++x) ++hist[g[x]];
  }
  int paper = 255;
  for (long acc = 0, v = 0; v < 256; ++v) {
    acc += hist[v];
    if (acc >= 0.9 * gray.total()) {
      paper = static_cast<int>(v);
      break;
    }
  }
  cv::Mat ink;
  cv::threshold(gray, ink, std::max(0, paper - 60), 255, cv::THRESH_BINARY_INV);
  const double ink_fraction = cv::countNonZero(ink) / static_cast<double>(ink.total());
  double lo = 0, hi = 0;
  cv::minMaxLoc(gray, &lo, &hi);
  if (hi - lo < 40 || ink_fraction < 1e-4) {
    throw wf::InputError(name + ": the image has no dark lines (blank or all white): not a floor plan");
  }
  if (ink_fraction > 0.6) {
    throw wf::InputError(name + ": " + std::to_string(static_cast<int>(ink_fraction * 100)) +
                         "% of the image is dark: expected dark walls on light paper");
  }
  const auto px = [&](double m) { return std::max(1, static_cast<int>(std::lround(m / scale))); };

  // Components smaller than a room-number label in both directions are text or symbols.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(ink, labels, stats, centroids, 8, CV_32S);
  const int min_extent = px(1.0);
  std::vector<uchar> keep(n, 0);
  for (int i = 1; i < n; ++i) {
    keep[i] = std::max(stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)) >=
              min_extent;
  }
  cv::Mat mask(ink.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < ink.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < ink.cols; ++x) m[x] = keep[l[x]] ? 255 : 0;
  }
  const int close_px = px(0.35);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, {close_px, close_px}));
  const int len_px = px(o.min_wall_length_m);
  cv::Mat horizontal, vertical;
  cv::morphologyEx(mask, horizontal, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {len_px, 1}));
  cv::morphologyEx(mask, vertical, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {1, len_px}));

  const double H = gray.rows;
  const auto world = [&](double u, double v) { return Eigen::Vector2d(u * scale, (H - 1 - v) * scale); };
  std::vector<WallBox> walls;
  for (const PixelRect& r : RowRectangles(horizontal, len_px)) {
    const double v = 0.5 * (r.y0 + r.y1);
    walls.push_back({world(r.x0 - 0.5, v), world(r.x1 + 0.5, v),
                     std::max((r.y1 - r.y0 + 1) * scale, o.default_wall_thickness_m)});
  }
  cv::Mat vt;
  cv::transpose(vertical, vt);
  for (const PixelRect& r : RowRectangles(vt, len_px)) {
    // In the transposed mask x is v and y is u.
    const double u = 0.5 * (r.y0 + r.y1);
    walls.push_back({world(u, r.x1 + 0.5), world(u, r.x0 - 0.5),
                     std::max((r.y1 - r.y0 + 1) * scale, o.default_wall_thickness_m)});
  }
  if (walls.empty()) {
    throw wf::InputError(name + ": no straight walls of at least " + Num(o.min_wall_length_m) +
                         " m found at " + Num(scale) + " m/px: wrong scale or not a floor plan");
  }
  return Merge(std::move(walls), 3 * scale, 1e9, 2 * scale);
}

// Removes all wall material inside the rectangle centred at c with axes (along, normal) and half
// sizes (ha, hn). Walls parallel or perpendicular to `along` are clipped exactly; others are kept.
std::vector<WallBox> ClearRectangle(const std::vector<WallBox>& walls, const Eigen::Vector2d& c,
                                    const Eigen::Vector2d& along, double ha, double hn) {
  const Eigen::Vector2d normal = Perp(along);
  std::vector<WallBox> out;
  for (const WallBox& w : walls) {
    Eigen::Vector2d d = w.p1_m - w.p0_m;
    const double len = d.norm();
    if (len < 1e-9) continue;
    d /= len;
    // Work in the rectangle's frame: is the wall along `along` or along `normal`?
    const bool parallel = std::abs(Cross(d, along)) < 0.02;
    const bool perpendicular = std::abs(d.dot(along)) < 0.02;
    if (!parallel && !perpendicular) {
      out.push_back(w);
      continue;
    }
    const Eigen::Vector2d axis = parallel ? along : normal;
    const Eigen::Vector2d cross_axis = parallel ? normal : along;
    const double h_axis = parallel ? ha : hn, h_cross = parallel ? hn : ha;
    const double offset = (w.p0_m - c).dot(cross_axis);
    if (std::abs(offset) > h_cross + w.thickness_m / 2) {
      out.push_back(w);
      continue;
    }
    double s0 = (w.p0_m - c).dot(axis), s1 = (w.p1_m - c).dot(axis);
    const bool flipped = s0 > s1;
    if (flipped) std::swap(s0, s1);
    const auto point = [&](double s) { return c + axis * s + cross_axis * offset; };
    std::vector<std::pair<double, double>> keep;
    if (s0 < -h_axis) keep.push_back({s0, std::min(s1, -h_axis)});
    if (s1 > h_axis) keep.push_back({std::max(s0, h_axis), s1});
    for (const auto& [a, b] : keep) {
      if (b - a < 0.02) continue;
      out.push_back(flipped ? WallBox{point(b), point(a), w.thickness_m}
                            : WallBox{point(a), point(b), w.thickness_m});
    }
  }
  return out;
}

// A door gap drawn in a wall line: the free interval between two collinear wall pieces.
struct DrawnGap {
  Eigen::Vector2d centre_m;
  double width_m = 0.0;
  double thickness_m = 0.0;
};

// The drawn gap nearest `p` in a wall line parallel to `along` (axis-aligned plans) whose centre line
// passes within R = max(door_search_radius_m, 0.9 m) of p: the free interval between wall pieces on
// that line that contains p's projection or starts within R of it, 0.6 to 3 m wide (wider is an
// open end, not a door). Lines closer to p win, then gaps closer along the line.
std::optional<DrawnGap> FindDrawnGap(const std::vector<WallBox>& walls, const Eigen::Vector2d& p,
                                     const Eigen::Vector2d& along_in, const BuildingOptions& o) {
  const Eigen::Vector2d along = along_in.normalized(), across = Perp(along);
  constexpr double kMinGap = 0.6, kMaxGap = 3.0;
  // Annotated door nodes sit up to a door's depth off the wall line (0.6 m in the CMU-Q graphs).
  const double R = std::max(o.door_search_radius_m, 0.9);
  std::optional<DrawnGap> best;
  double best_score = 1e300;
  for (const WallBox& line : walls) {
    const Eigen::Vector2d d = line.p1_m - line.p0_m;
    if (d.norm() < 1e-9 || std::abs(Cross(d.normalized(), along)) > 0.02) continue;
    const double c = line.p0_m.dot(across);
    if (std::abs(c - p.dot(across)) > R) continue;
    // Every wall piece on this line (centre lines within half the thickness), as intervals along it.
    std::vector<std::pair<double, double>> pieces;
    for (const WallBox& w : walls) {
      const Eigen::Vector2d e = w.p1_m - w.p0_m;
      if (e.norm() < 1e-9 || std::abs(Cross(e.normalized(), along)) > 0.02) continue;
      if (std::abs(w.p0_m.dot(across) - c) > line.thickness_m / 2) continue;
      pieces.push_back(std::minmax(w.p0_m.dot(along), w.p1_m.dot(along)));
    }
    std::sort(pieces.begin(), pieces.end());
    const double s = p.dot(along);
    double reach = -1e300;  // end of the union so far
    for (size_t i = 0; i < pieces.size(); ++i) {
      if (i > 0 && pieces[i].first > reach) {
        const double lo = reach, hi = pieces[i].first, width = hi - lo;
        const double off_along = s < lo ? lo - s : (s > hi ? s - hi : 0.0);
        if (width >= kMinGap && width <= kMaxGap && off_along <= R) {
          const double score = std::abs(c - p.dot(across)) + off_along;
          if (score < best_score - 1e-9) {
            best_score = score;
            best = DrawnGap{across * c + along * ((lo + hi) / 2), width, line.thickness_m};
          }
        }
      }
      reach = std::max(reach, pieces[i].second);
    }
  }
  return best;
}

}  // namespace

void BuildingOptions::Validate() const {
  const auto range = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
      throw wf::InputError(std::string("building.") + field + " = " + Num(v) + ": must be in [" +
                           Num(lo) + ", " + Num(hi) + "]");
    }
  };
  range("wall_height_m", wall_height_m, 1.5, 10.0);
  range("default_wall_thickness_m", default_wall_thickness_m, 0.01, 1.0);
  range("door_width_m", door_width_m, 0.6, 3.0);
  range("door_search_radius_m", door_search_radius_m, 0.05, 3.0);
  range("sign_height_m", sign_height_m, 0.3, wall_height_m - 0.15);
  range("min_wall_length_m", min_wall_length_m, 0.1, 5.0);
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleSpec& ob = obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if (ob.shape != ObstacleSpec::Shape::kMesh &&
        !(ob.half_size_m.minCoeff() > 0.0 && ob.half_size_m.maxCoeff() < 20.0)) {
      throw wf::InputError("building." + f + ".half_size_m: each must be in (0, 20) m");
    }
    if (ob.shape == ObstacleSpec::Shape::kMesh && !(ob.mesh_scale > 0.0)) {
      throw wf::InputError("building." + f + ".mesh_scale = " + Num(ob.mesh_scale) + ": must be > 0");
    }
  }
  for (size_t i = 0; i < stairs.size(); ++i) {
    const StairsSpec& s = stairs[i];
    const std::string f = "building.stairs[" + std::to_string(i) + "]";
    if (s.steps < 1 || s.steps > 40) throw wf::InputError(f + ".steps = " + std::to_string(s.steps) + ": must be in [1, 40]");
    range((f.substr(9) + ".width_m").c_str(), s.width_m, 0.5, 5.0);
    range((f.substr(9) + ".rise_m").c_str(), s.rise_m, 0.05, 0.3);
    range((f.substr(9) + ".run_m").c_str(), s.run_m, 0.15, 0.6);
    const double quarter = s.yaw_rad / (M_PI / 2);
    if (!s.up && std::abs(quarter - std::round(quarter)) > 1e-6) {
      throw wf::InputError(f + ".yaw_rad = " + Num(s.yaw_rad) +
                           ": a downward flight must run along x or y (a multiple of pi/2)");
    }
  }
  for (size_t i = 0; i < crosswalks.size(); ++i) {
    const CrosswalkSpec& c = crosswalks[i];
    const std::string f = "crosswalks[" + std::to_string(i) + "]";
    range((f + ".length_m").c_str(), c.length_m, 0.5, 50.0);
    range((f + ".width_m").c_str(), c.width_m, 0.5, 50.0);
    range((f + ".stripe_m").c_str(), c.stripe_m, 0.1, c.length_m);
  }
}

std::vector<WallBox> MergeCollinearWalls(std::vector<WallBox> walls) {
  return Merge(std::move(walls), 1e-3, 1e-3, 1e-3);
}

std::vector<WallBox> CutOpening(const std::vector<WallBox>& walls, const Eigen::Vector2d& centre,
                                const Eigen::Vector2d& along_in, double width_m, double max_offset_m) {
  const Eigen::Vector2d along = along_in.normalized();
  std::vector<WallBox> out;
  for (const WallBox& w : walls) {
    Eigen::Vector2d d = w.p1_m - w.p0_m;
    if (d.norm() < 1e-9 || std::abs(Cross(d.normalized(), along)) > 0.01 ||
        std::abs((w.p0_m - centre).dot(Perp(along))) > max_offset_m) {
      out.push_back(w);
      continue;
    }
    const std::vector<WallBox> clipped =
        ClearRectangle({w}, centre, along, width_m / 2, max_offset_m + w.thickness_m);
    out.insert(out.end(), clipped.begin(), clipped.end());
  }
  return out;
}

BuildingModel BuildingModel::FromTruth(const PlanTruth& truth, const BuildingOptions& options) {
  options.Validate();
  truth.Validate();
  BuildingModel b;
  b.options_ = options;
  b.source_ = "plan truth (" + truth.layout + ", seed " + std::to_string(truth.seed) + ")";
  const double s = truth.scale_m_per_px;
  std::vector<WallBox> walls;
  for (const WallSegment& seg : truth.walls) {
    const Eigen::Vector2d a = truth.PixelToWorld(seg.p0_px), c = truth.PixelToWorld(seg.p1_px);
    const double t = seg.thickness_px * s;
    if ((c - a).norm() < 1e-9 || t <= 0) continue;
    walls.push_back({a, c, t});
  }
  // plan_truth.h's segments already reach through the walls they meet (generated plans), so they are
  // taken as they are. A truth written with bare centre lines instead (an end lying on another wall's
  // centre line) would notch at its corners: such an end is extended by half its thickness.
  {
    std::vector<WallBox> extended = walls;
    for (size_t i = 0; i < walls.size(); ++i) {
      const Eigen::Vector2d u = (walls[i].p1_m - walls[i].p0_m).normalized();
      const auto on_centre_line = [&](const Eigen::Vector2d& e) {
        for (size_t j = 0; j < walls.size(); ++j) {
          if (j == i) continue;
          const Eigen::Vector2d v = (walls[j].p1_m - walls[j].p0_m).normalized();
          if (std::abs(Cross(u, v)) > 0.5 && DistanceToWall(walls[j], e) < 1e-3) return true;
        }
        return false;
      };
      const double h = walls[i].thickness_m / 2;
      if (on_centre_line(walls[i].p0_m)) extended[i].p0_m -= u * h;
      if (on_centre_line(walls[i].p1_m)) extended[i].p1_m += u * h;
    }
    walls = MergeCollinearWalls(std::move(extended));
  }
  for (const Door& door : truth.doors) {
    const Eigen::Vector2d h = truth.PixelToWorld(door.hinge_px), l = truth.PixelToWorld(door.latch_px);
    if ((l - h).norm() < 1e-6) continue;
    DoorPassage o;
    o.room = door.room;
    o.centre_m = (h + l) / 2;
    o.along = (l - h).normalized();
    o.width_m = (l - h).norm();
    o.wall_thickness_m = JambThickness(walls, o.centre_m, o.along, options.default_wall_thickness_m);
    const Eigen::Vector2d n = Perp(o.along);
    Eigen::Vector2d side = truth.PixelToWorld(door.anchor_px) - o.centre_m;
    if (side.norm() < 1e-6) {
      if (const Room* r = truth.FindRoom(door.room); r && !r->polygon_px.empty()) {
        side = o.centre_m - truth.PixelToWorld(r->label_px);
      }
    }
    o.to_corridor = side.dot(n) >= 0 ? n : Eigen::Vector2d(-n);
    walls = CutOpening(walls, o.centre_m, o.along, o.width_m, o.wall_thickness_m);
    b.doors_.push_back(o);
  }
  b.walls_ = std::move(walls);
  for (const Room& r : truth.rooms) {
    RoomInfo info{r.label, {}, truth.PixelToWorld(r.label_px)};
    for (const auto& p : r.polygon_px) info.polygon_m.push_back(truth.PixelToWorld(p));
    b.rooms_.push_back(std::move(info));
  }
  for (const GraphNode& n : truth.graph_nodes) b.corridor_points_m_.push_back(truth.PixelToWorld(n.px));
  for (const Landmark& l : truth.landmarks) {
    int door = -1;
    for (size_t i = 0; i < truth.doors.size() && l.door_id >= 0; ++i) {
      if (truth.doors[i].id == l.door_id) door = static_cast<int>(i);
    }
    // Door indices of the truth and of doors_ agree unless a zero-width door was dropped.
    if (door >= 0 && (door >= static_cast<int>(b.doors_.size()) ||
                      (b.doors_[door].centre_m - truth.PixelToWorld((truth.doors[door].hinge_px +
                                                                     truth.doors[door].latch_px) / 2))
                              .norm() > 1e-6)) {
      door = -1;
    }
    b.landmarks_m_.push_back({l.label.empty() ? l.kind : l.label, truth.PixelToWorld(l.px), door});
  }
  b.Finish();
  return b;
}

BuildingModel BuildingModel::FromPlanImage(const std::filesystem::path& image,
                                           const std::filesystem::path& annotations,
                                           double scale, const BuildingOptions& options) {
  return FromPlanImage(image, ReadPlanAnnotations(annotations), scale, options);
}

/* Rooms and hallway points are the annotation's nodes; each door node becomes a passage serving the
   room the graph joins it to (AssignDoors: edges first, the door's name only where no edge says), and
   that room node's position orients the door. */
BuildingModel BuildingModel::FromPlanImage(const std::filesystem::path& image, const PlanAnnotations& annotations,
                                           double scale, const BuildingOptions& options) {
  options.Validate();
  if (!(scale > 0.0 && scale <= 1.0)) {
    throw wf::InputError("scale_m_per_px = " + Num(scale) + ": must be in (0, 1] metres per pixel");
  }
  const cv::Mat gray = ReadPlanGray(image);
  annotations.CheckInsideImage(gray.cols, gray.rows);
  BuildingModel b;
  b.options_ = options;
  b.source_ = "plan image " + image.filename().string() + " with " +
              std::filesystem::path(annotations.source).filename().string() + " at " + Num(scale) + " m/px";
  std::vector<WallBox> walls = ExtractWalls(gray, scale, options, image.string());
  const auto world = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(p.x() * scale, (gray.rows - 1 - p.y()) * scale);
  };
  for (const AnnotationNode& n : annotations.nodes) {
    if (n.kind == AnnotationKind::kRoom) {
      b.rooms_.push_back({n.name, {}, world(n.px)});
    } else if (n.kind == AnnotationKind::kHallway) {
      b.corridor_points_m_.push_back(world(n.px));
    }
  }
  for (const DoorAssignment& assigned : AssignDoors(annotations)) {
    const AnnotationNode& n = annotations.nodes[assigned.door];
    const std::optional<Eigen::Vector2d> room_m =
        assigned.room_node >= 0 ? std::optional(world(annotations.nodes[assigned.room_node].px)) : std::nullopt;
    DoorPassage o;
    o.room = assigned.room;  // empty for entrance_door, pantry_door: no number plate
    o.centre_m = world(n.px);
    o.width_m = options.door_width_m;
    double dist = 0;
    const int wi = NearestWall(walls, o.centre_m, &dist);
    if (wi < 0 || dist > options.door_search_radius_m) {
      // A door node in open space: nothing to cut; orient it along +x.
      o.along = {1, 0};
      o.wall_thickness_m = options.default_wall_thickness_m;
    } else {
      o.along = (walls[wi].p1_m - walls[wi].p0_m).normalized();
      o.wall_thickness_m = walls[wi].thickness_m;
    }
    // The room lies behind its door: the axis closest to room -> door is the door's normal (plans
    // handled here are axis-aligned), which is more reliable than the nearest wall at a corner.
    if (room_m && (o.centre_m - *room_m).norm() > 1e-6) {
      const Eigen::Vector2d v = o.centre_m - *room_m;
      o.to_corridor = std::abs(v.x()) >= std::abs(v.y()) ? Eigen::Vector2d(v.x() > 0 ? 1 : -1, 0)
                                                         : Eigen::Vector2d(0, v.y() > 0 ? 1 : -1);
      o.along = Perp(o.to_corridor);
    } else {
      // No room node: the door's normal is the axis with the longer free run on both sides.
      const auto free_run = [&](const Eigen::Vector2d& dir) {
        double r = 0.3;  // start outside the jambs' own wall
        for (; r < 3.0; r += 0.05) {
          const Eigen::Vector2d p = o.centre_m + dir * r;
          bool inside = false;
          for (const WallBox& w : walls) inside |= DistanceToWall(w, p) < w.thickness_m / 2;
          if (inside) break;
        }
        return r;
      };
      const double along_x = std::min(free_run({1, 0}), free_run({-1, 0}));
      const double along_y = std::min(free_run({0, 1}), free_run({0, -1}));
      o.to_corridor = along_x >= along_y ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
      o.along = Perp(o.to_corridor);
    }
    // The annotated door point is only roughly in the drawn gap: snap the door to the gap the plan
    // draws in a wall line near it, and clear only that gap's footprint (partition ends drawn into
    // it). Where no gap is drawn, clear a door-wide passage through every wall near the point, deep
    // enough for a walker to pass.
    if (wi >= 0 && dist <= options.door_search_radius_m) {
      std::optional<DrawnGap> gap = FindDrawnGap(walls, o.centre_m, o.along, options);
      if (!gap) {
        // The room node may sit diagonally from its door: try the wall line across the guess.
        const Eigen::Vector2d other = Perp(o.along);
        if ((gap = FindDrawnGap(walls, o.centre_m, other, options))) {
          o.along = other;
          o.to_corridor = Perp(other);
          if (room_m && (gap->centre_m - *room_m).dot(o.to_corridor) < 0) {
            o.to_corridor = -o.to_corridor;
          }
        }
      }
      if (gap) {
        o.centre_m = gap->centre_m;
        o.width_m = gap->width_m;
        o.wall_thickness_m = gap->thickness_m;
        o.snapped_to_gap = true;
        walls = ClearRectangle(walls, o.centre_m, o.along, o.width_m / 2, o.wall_thickness_m / 2 + 0.35);
      } else {
        walls = ClearRectangle(walls, o.centre_m, o.along, o.width_m / 2,
                               options.door_search_radius_m + o.wall_thickness_m / 2 + 0.3);
      }
    }
    b.doors_.push_back(o);
  }
  b.walls_ = std::move(walls);
  b.Finish();
  return b;
}

void BuildingModel::Finish() {
  WF_DEMAND(!walls_.empty());
  min_m_ = Eigen::Vector2d::Constant(1e300);
  max_m_ = Eigen::Vector2d::Constant(-1e300);
  for (const WallBox& w : walls_) {
    for (const Eigen::Vector2d& p : {w.p0_m, w.p1_m}) {
      min_m_ = min_m_.cwiseMin(p - Eigen::Vector2d::Constant(w.thickness_m));
      max_m_ = max_m_.cwiseMax(p + Eigen::Vector2d::Constant(w.thickness_m));
    }
  }
  // A sign point must lie on a wall face: try beside the latch side, then the hinge side.
  constexpr double kPlateHalfThickness = 0.004, kGap = 0.002;
  const auto on_wall = [&](const Eigen::Vector2d& p, double half_width, double* thickness) {
    for (const WallBox& w : walls_) {
      double s = 0;
      const double d = DistanceToWall(w, p, &s);
      if (d < 1e-3 && s >= half_width && s <= w.Length() - half_width) {
        *thickness = w.thickness_m;
        return true;
      }
    }
    return false;
  };
  // Beside the latch side of the door if that is wall, else beside the hinge side, on the corridor
  // face, facing the corridor.
  const auto beside_door = [&](const DoorPassage& d, SignPlate plate) {
    const double offset = d.width_m / 2 + 0.12 + plate.width_m / 2;
    double t = d.wall_thickness_m;
    Eigen::Vector2d p = d.centre_m + d.along * offset;
    if (!on_wall(p, plate.width_m / 2, &t)) {
      const Eigen::Vector2d q = d.centre_m - d.along * offset;
      if (on_wall(q, plate.width_m / 2, &t)) p = q;
    }
    const Eigen::Vector2d face = p + d.to_corridor * (t / 2 + kPlateHalfThickness + kGap);
    plate.centre_m.x() = face.x();
    plate.centre_m.y() = face.y();
    plate.facing = d.to_corridor;
    return plate;
  };
  for (const DoorPassage& d : doors_) {
    if (d.room.empty()) continue;
    SignPlate plate;
    plate.text = d.room;
    plate.kind = "door";
    plate.centre_m.z() = options_.sign_height_m;
    signs_.push_back(beside_door(d, plate));
  }
  for (const LandmarkAt& l : landmarks_m_) {
    SignPlate plate;
    plate.text = l.text;
    plate.kind = "landmark";
    plate.width_m = 0.45;
    plate.centre_m.z() = options_.sign_height_m + 0.5;
    if (l.door >= 0) {
      signs_.push_back(beside_door(doors_[l.door], plate));
      continue;
    }
    // No door known: on the wall nearest the label, facing the label's side.
    double dist = 0;
    const int wi = NearestWall(walls_, l.xy_m, &dist);
    if (wi < 0) continue;
    const WallBox& w = walls_[wi];
    double s = 0;
    DistanceToWall(w, l.xy_m, &s);
    const Eigen::Vector2d u = (w.p1_m - w.p0_m).normalized();
    const Eigen::Vector2d foot = w.p0_m + u * s;
    Eigen::Vector2d n = Perp(u);
    if ((l.xy_m - foot).dot(n) < 0) n = -n;
    const Eigen::Vector2d face = foot + n * (w.thickness_m / 2 + kPlateHalfThickness + kGap);
    plate.centre_m.x() = face.x();
    plate.centre_m.y() = face.y();
    plate.facing = n;
    signs_.push_back(plate);
  }
}

namespace {

Eigen::Vector2d Dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

// Stairwell of a downward flight: the steps plus a landing of one metre at the bottom.
std::pair<Eigen::Vector2d, Eigen::Vector2d> StairwellBox(const StairsSpec& s) {
  const Eigen::Vector2d d = Dir(s.yaw_rad), n = Perp(d);
  const double length = s.steps * s.run_m + 1.0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (double a : {0.0, length}) {
    for (double b : {-s.width_m / 2, s.width_m / 2}) {
      const Eigen::Vector2d p = s.start_m + d * a + n * b;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  return {lo, hi};
}

Solid Box(Solid::Role role, const Eigen::Vector3d& c, const Eigen::Vector3d& h, double yaw = 0.0) {
  Solid s;
  s.role = role;
  s.centre_m = c;
  s.half_size_m = h;
  s.yaw_rad = yaw;
  return s;
}

}  // namespace

std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> FloorOpenings(const BuildingModel& b) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> out;
  for (const StairsSpec& s : b.options().stairs) {
    if (!s.up) out.push_back(StairwellBox(s));
  }
  return out;
}

std::vector<Solid> BuildingSolids(const BuildingModel& b, bool ceiling,
                                  const std::vector<MeshBounds>& mesh_bounds) {
  const BuildingOptions& o = b.options();
  const double H = o.wall_height_m;
  std::vector<Solid> out;
  for (const WallBox& w : b.walls()) {
    const Eigen::Vector2d c = (w.p0_m + w.p1_m) / 2, d = w.p1_m - w.p0_m;
    out.push_back(Box(Solid::Role::kWall, {c.x(), c.y(), H / 2}, {d.norm() / 2, w.thickness_m / 2, H / 2},
                      std::atan2(d.y(), d.x())));
  }
  // Floor: slabs between the x edges of the openings, each split in y around the openings it meets.
  constexpr double kMargin = 0.5, kFloorHalf = 0.05;
  const Eigen::Vector2d lo = b.min_m() - Eigen::Vector2d::Constant(kMargin);
  const Eigen::Vector2d hi = b.max_m() + Eigen::Vector2d::Constant(kMargin);
  const auto holes = FloorOpenings(b);
  std::vector<double> xs = {lo.x(), hi.x()};
  for (const auto& [a, c] : holes) {
    xs.push_back(std::clamp(a.x(), lo.x(), hi.x()));
    xs.push_back(std::clamp(c.x(), lo.x(), hi.x()));
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1];
    if (x1 - x0 < 1e-6) continue;
    std::vector<std::pair<double, double>> cuts;
    for (const auto& [a, c] : holes) {
      if (a.x() < x1 - 1e-9 && c.x() > x0 + 1e-9) cuts.push_back({a.y(), c.y()});
    }
    std::sort(cuts.begin(), cuts.end());
    double y = lo.y();
    const auto emit = [&](double y0, double y1) {
      if (y1 - y0 < 1e-6) return;
      out.push_back(Box(Solid::Role::kFloor, {(x0 + x1) / 2, (y0 + y1) / 2, -kFloorHalf},
                        {(x1 - x0) / 2, (y1 - y0) / 2, kFloorHalf}));
    };
    for (const auto& [c0, c1] : cuts) {
      emit(y, std::max(y, c0));
      y = std::max(y, c1);
    }
    emit(y, hi.y());
  }
  if (ceiling) {
    const Eigen::Vector2d c = (lo + hi) / 2, h = (hi - lo) / 2;
    out.push_back(Box(Solid::Role::kCeiling, {c.x(), c.y(), H + 0.05}, {h.x(), h.y(), 0.05}));
  }
  for (const StairsSpec& s : o.stairs) {
    const Eigen::Vector2d d = Dir(s.yaw_rad);
    const double total = s.steps * s.rise_m;
    for (int i = 0; i < s.steps; ++i) {
      const Eigen::Vector2d c = s.start_m + d * (s.run_m * (i + 0.5));
      if (s.up) {
        const double top = s.rise_m * (i + 1);
        out.push_back(Box(Solid::Role::kStairs, {c.x(), c.y(), top / 2},
                          {s.run_m / 2, s.width_m / 2, top / 2}, s.yaw_rad));
      } else {
        const double top = -s.rise_m * (i + 1), bottom = -total - 2 * kFloorHalf;
        out.push_back(Box(Solid::Role::kStairs, {c.x(), c.y(), (top + bottom) / 2},
                          {s.run_m / 2, s.width_m / 2, (top - bottom) / 2}, s.yaw_rad));
      }
    }
    if (!s.up) {
      // Landing at the bottom and the stairwell's side and end walls, down to the lower floor.
      const Eigen::Vector2d n = Perp(d);
      const double len = s.steps * s.run_m + 1.0, bottom = -total - 2 * kFloorHalf;
      const Eigen::Vector2d land = s.start_m + d * (s.steps * s.run_m + 0.5);
      out.push_back(Box(Solid::Role::kStairs, {land.x(), land.y(), (-total + bottom) / 2},
                        {0.5, s.width_m / 2, kFloorHalf}, s.yaw_rad));
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector2d c = s.start_m + d * (len / 2) + n * side * (s.width_m / 2 + 0.05);
        out.push_back(Box(Solid::Role::kWall, {c.x(), c.y(), bottom / 2}, {len / 2, 0.05, -bottom / 2},
                          s.yaw_rad));
      }
      const Eigen::Vector2d e = s.start_m + d * (len + 0.05);
      out.push_back(Box(Solid::Role::kWall, {e.x(), e.y(), bottom / 2},
                        {0.05, s.width_m / 2 + 0.1, -bottom / 2}, s.yaw_rad));
    }
  }
  for (const CrosswalkSpec& c : o.crosswalks) {
    const Eigen::Vector2d d = Dir(c.yaw_rad);
    const int stripes = std::max(1, static_cast<int>(std::floor(c.length_m / (2 * c.stripe_m))));
    const double span = (2 * stripes - 1) * c.stripe_m;
    for (int i = 0; i < stripes; ++i) {
      const Eigen::Vector2d p = c.centre_m + d * (-span / 2 + c.stripe_m * (2 * i + 0.5));
      Solid s = Box(Solid::Role::kCrosswalk, {p.x(), p.y(), 0.001}, {c.stripe_m / 2, c.width_m / 2, 0.001},
                    c.yaw_rad);
      s.collides = false;
      out.push_back(s);
    }
  }
  for (size_t i = 0; i < o.obstacles.size(); ++i) {
    const ObstacleSpec& ob = o.obstacles[i];
    if (ob.shape == ObstacleSpec::Shape::kBox) {
      out.push_back(Box(Solid::Role::kObstacle, {ob.xy_m.x(), ob.xy_m.y(), ob.half_size_m.z()},
                        ob.half_size_m, ob.yaw_rad));
    } else if (ob.shape == ObstacleSpec::Shape::kCylinder) {
      Solid s = Box(Solid::Role::kObstacle, {ob.xy_m.x(), ob.xy_m.y(), ob.half_size_m.z()},
                    {ob.half_size_m.x(), ob.half_size_m.x(), ob.half_size_m.z()}, ob.yaw_rad);
      s.shape = Solid::Shape::kCylinder;
      out.push_back(s);
    } else {
      WF_DEMAND(i < mesh_bounds.size());
      const MeshBounds& mb = mesh_bounds[i];
      // The mesh is placed so that its bounding box stands on the floor, centred at xy.
      Solid v = Box(Solid::Role::kMeshVisual, {ob.xy_m.x(), ob.xy_m.y(), 0.0}, mb.half_size_m, ob.yaw_rad);
      v.shape = Solid::Shape::kMesh;
      v.mesh_index = static_cast<int>(i);
      v.collides = false;
      out.push_back(v);
      Solid p = Box(Solid::Role::kProxy, {ob.xy_m.x(), ob.xy_m.y(), mb.half_size_m.z()}, mb.half_size_m,
                    ob.yaw_rad);
      p.visible = false;
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace worlds
