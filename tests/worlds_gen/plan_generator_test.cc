// The floor-plan generator: determinism, room counts and labels, geometric consistency of the truth
// (door gaps in walls, anchors in corridors, a connected graph in free space), strict JSON round trips,
// the snapshot homography, the symmetric and blank-stretch corridors, defaults kept, option validation.
#include <algorithm>
#include <filesystem>
#include <queue>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "tests/support/test_support.h"
#include "worlds/plan_generator.h"

namespace worlds {
namespace {

std::vector<uchar> Png(const cv::Mat& m) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", m, bytes));
  return bytes;
}

PlanGeneratorOptions Options(unsigned seed, const std::string& layout, int rooms, const std::string& style,
                             bool snapshot = false) {
  PlanGeneratorOptions o;
  o.seed = seed;
  o.layout = layout;
  o.rooms = rooms;
  o.wall_style = style;
  o.snapshot = snapshot;
  return o;
}

bool InWall(const WallSegment& w, const Eigen::Vector2d& p, double inflate = 0.0) {
  const Eigen::Vector2d d = (w.p1_px - w.p0_px).normalized();
  const double along = (p - w.p0_px).dot(d), len = (w.p1_px - w.p0_px).norm();
  const double across = std::abs((p - w.p0_px).dot(Eigen::Vector2d(-d.y(), d.x())));
  return along > -inflate && along < len + inflate && across < 0.5 * w.thickness_px + inflate;
}

bool InAnyWall(const PlanTruth& t, const Eigen::Vector2d& p, double inflate = 0.0) {
  for (const WallSegment& w : t.walls) {
    if (InWall(w, p, inflate)) return true;
  }
  return false;
}

bool InPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  std::vector<cv::Point2f> c;
  for (const auto& q : poly) c.push_back({float(q.x()), float(q.y())});
  return cv::pointPolygonTest(c, cv::Point2f(float(p.x()), float(p.y())), false) > 0;
}

bool OnSegment(const WallSegment& w, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = (w.p1_px - w.p0_px).normalized();
  const double along = (p - w.p0_px).dot(d), len = (w.p1_px - w.p0_px).norm();
  return std::abs((p - w.p0_px).dot(Eigen::Vector2d(-d.y(), d.x()))) < 1e-6 && along > -1e-6 && along < len + 1e-6;
}

double DistanceToPolygonBoundary(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = 1e18;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

TEST(PlanGenerator, SameSeedGivesIdenticalBytes) {
  for (bool snapshot : {false, true}) {
    const PlanGeneratorOptions o = Options(11, "T", 24, "double", snapshot);
    const GeneratedPlan a = GeneratePlan(o), b = GeneratePlan(o);
    EXPECT_EQ(Png(a.image), Png(b.image));
    EXPECT_EQ(Png(a.clean), Png(b.clean));
    EXPECT_EQ(PlanTruthToJson(a.truth), PlanTruthToJson(b.truth));
  }
}

TEST(PlanGenerator, DifferentSeedsDiffer) {
  const GeneratedPlan a = GeneratePlan(Options(1, "double", 20, "solid"));
  const GeneratedPlan b = GeneratePlan(Options(2, "double", 20, "solid"));
  EXPECT_NE(Png(a.image), Png(b.image));
  EXPECT_NE(PlanTruthToJson(a.truth), PlanTruthToJson(b.truth));
}

// Every structural property the parser's scoring and the world builder rely on.
void CheckTruth(const GeneratedPlan& plan, const PlanGeneratorOptions& o) {
  const PlanTruth& t = plan.truth;
  SCOPED_TRACE(o.layout + " " + o.wall_style + " rooms=" + std::to_string(o.rooms) + " seed=" + std::to_string(o.seed));
  ASSERT_EQ(static_cast<int>(t.rooms.size()), o.rooms);
  EXPECT_EQ(t.image_width, plan.clean.cols);
  EXPECT_EQ(t.image_height, plan.clean.rows);
  std::set<std::string> labels;
  for (const Room& r : t.rooms) {
    labels.insert(r.label);
    EXPECT_EQ(r.label.size(), o.floor >= 10 ? 4u : 3u) << r.label;
    EXPECT_EQ(r.label.substr(0, r.label.size() - 2), std::to_string(o.floor)) << r.label;
    EXPECT_TRUE(InPolygon(r.polygon_px, r.label_px)) << r.label;
    // The label is printed: its centre has dark ink within a few pixels.
    cv::Mat gray;
    cv::cvtColor(plan.clean, gray, cv::COLOR_BGR2GRAY);
    double lo = 255;
    cv::minMaxLoc(gray(cv::Rect(int(r.label_px.x()) - 3, int(r.label_px.y()) - 3, 7, 7)), &lo);
    EXPECT_LT(lo, 100) << r.label;

    const Door* d = t.FindDoor(r.door_id);
    ASSERT_NE(d, nullptr) << r.label;
    EXPECT_EQ(d->room, r.label);
    // The gap lies on the room's boundary, no wall covers it, and walls end exactly at both its ends.
    const Eigen::Vector2d gap_c = 0.5 * (d->hinge_px + d->latch_px);
    EXPECT_LT(DistanceToPolygonBoundary(r.polygon_px, gap_c), 1e-6) << r.label;
    EXPECT_FALSE(InAnyWall(t, gap_c)) << r.label;
    int ends = 0;
    for (const WallSegment& w : t.walls) {
      for (const Eigen::Vector2d& e : {w.p0_px, w.p1_px}) {
        if ((e - d->hinge_px).norm() < 1e-6 || (e - d->latch_px).norm() < 1e-6) ++ends;
      }
    }
    EXPECT_EQ(ends, 2) << r.label;
    const double width_m = d->width_px * t.scale_m_per_px;
    EXPECT_TRUE(d->double_leaf ? (width_m > 1.55 && width_m < 1.85) : (width_m > 0.85 && width_m < 1.05))
        << r.label << " width " << width_m;
    // Rooms 3-8 m wide along the corridor (corner rooms may be a little wider), 4-7 m deep.
    const double w_m = (r.polygon_px[2] - r.polygon_px[0]).cwiseAbs().minCoeff() * t.scale_m_per_px;
    EXPECT_GE(w_m, 2.9) << r.label;
  }
  EXPECT_EQ(labels.size(), t.rooms.size());

  // Doors: the wall they sit in is a wall of the truth, split there; anchors in corridor free space.
  for (const Door& d : t.doors) {
    bool in_line = false;
    for (const WallSegment& w : t.walls) {
      Eigen::Vector2d e = (w.p1_px - w.p0_px).normalized();
      const Eigen::Vector2d n(-e.y(), e.x());
      if (std::abs((d.hinge_px - w.p0_px).dot(n)) < 1e-6 && std::abs((d.latch_px - w.p0_px).dot(n)) < 1e-6 &&
          (OnSegment(w, d.hinge_px) || OnSegment(w, d.latch_px))) {
        in_line = true;
      }
    }
    EXPECT_TRUE(in_line) << "door " << d.id;
    for (const Room& r : t.rooms) EXPECT_FALSE(InPolygon(r.polygon_px, d.anchor_px)) << "door " << d.id;
    bool in_corridor = false;
    for (const auto& c : t.corridors) in_corridor = in_corridor || InPolygon(c, d.anchor_px);
    EXPECT_TRUE(in_corridor) << "door " << d.id;
    EXPECT_FALSE(InAnyWall(t, d.anchor_px, 0.2 / t.scale_m_per_px)) << "door " << d.id;
    const double out_m = (d.anchor_px - 0.5 * (d.hinge_px + d.latch_px)).norm() * t.scale_m_per_px;
    EXPECT_NEAR(out_m, 0.7, 0.1);
  }

  // Landmarks: all five kinds, each with its door.
  std::set<std::string> kinds;
  for (const Landmark& l : t.landmarks) {
    kinds.insert(l.kind);
    EXPECT_NE(t.FindDoor(l.door_id), nullptr) << l.kind;
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"EXIT", "MEN", "WOMEN", "ELEVATOR", "STAIRS"}));

  // Graph: connected, every room anchor present, edges through free space, lengths exact.
  std::vector<std::vector<int>> adj(t.graph_nodes.size());
  for (const GraphEdge& e : t.graph_edges) {
    adj[e.a].push_back(e.b);
    adj[e.b].push_back(e.a);
    const Eigen::Vector2d a = t.graph_nodes[e.a].px, b = t.graph_nodes[e.b].px;
    EXPECT_NEAR(e.length_px, (a - b).norm(), 1e-9);
    for (int k = 0; k <= 20; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (k / 20.0);
      EXPECT_FALSE(InAnyWall(t, p, 0.1 / t.scale_m_per_px)) << "edge " << e.a << "-" << e.b;
      if (InAnyWall(t, p, 0.1 / t.scale_m_per_px)) return;
    }
  }
  std::vector<bool> seen(t.graph_nodes.size(), false);
  std::queue<int> q;
  q.push(0);
  seen[0] = true;
  while (!q.empty()) {
    const int n = q.front();
    q.pop();
    for (int m : adj[n]) {
      if (!seen[m]) seen[m] = true, q.push(m);
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), static_cast<long>(seen.size()));
  std::set<std::string> anchored;
  for (const GraphNode& n : t.graph_nodes) {
    if (n.kind == "anchor") anchored.insert(n.label);
  }
  EXPECT_EQ(anchored, labels);
}

TEST(PlanGenerator, EveryLayoutAndStyleIsConsistent) {
  unsigned seed = 100;
  for (const std::string layout : {"double", "L", "T", "loop"}) {
    for (const std::string style : {"solid", "double"}) {
      for (int rooms : {10, 27, 60}) {
        const PlanGeneratorOptions o = Options(++seed, layout, rooms, style);
        CheckTruth(GeneratePlan(o), o);
      }
    }
  }
}

TEST(PlanGenerator, ManySeedsAreConsistent) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const char* layouts[] = {"double", "L", "T", "loop"};
    const PlanGeneratorOptions o = Options(seed, layouts[seed % 4], 10 + static_cast<int>(seed * 37 % 51), "solid");
    CheckTruth(GeneratePlan(o), o);
  }
}

TEST(PlanGenerator, FourDigitLabels) {
  PlanGeneratorOptions o = Options(5, "L", 30, "solid");
  o.floor = 12;
  const GeneratedPlan p = GeneratePlan(o);
  CheckTruth(p, o);
  EXPECT_NE(p.truth.FindRoom("1201"), nullptr);
}

TEST(PlanGenerator, WallsAreDrawnAndGapsAreOpen) {
  const GeneratedPlan p = GeneratePlan(Options(8, "double", 20, "solid"));
  cv::Mat gray;
  cv::cvtColor(p.clean, gray, cv::COLOR_BGR2GRAY);
  for (const WallSegment& w : p.truth.walls) {
    const Eigen::Vector2d m = 0.5 * (w.p0_px + w.p1_px);
    EXPECT_LT(gray.at<uchar>(int(std::lround(m.y())), int(std::lround(m.x()))), 60);
  }
  for (const Door& d : p.truth.doors) {
    const Eigen::Vector2d m = 0.5 * (d.hinge_px + d.latch_px);
    EXPECT_GT(gray.at<uchar>(int(std::lround(m.y())), int(std::lround(m.x()))), 200) << "door " << d.id;
  }
}

TEST(PlanGenerator, TruthJsonRoundTripsExactly) {
  const GeneratedPlan p = GeneratePlan(Options(3, "loop", 33, "double", true));
  const std::filesystem::path dir = wftest::FreshTempDir("plan_truth_round_trip");
  WritePlanTruth(dir / "plan_truth.json", p.truth);
  const PlanTruth back = ReadPlanTruth(dir / "plan_truth.json");
  EXPECT_EQ(PlanTruthToJson(back), PlanTruthToJson(p.truth));
  ASSERT_TRUE(back.H_snapshot_plan.has_value());
  EXPECT_EQ(*back.H_snapshot_plan, *p.truth.H_snapshot_plan);
  ASSERT_EQ(back.doors.size(), p.truth.doors.size());
  for (size_t i = 0; i < back.doors.size(); ++i) {
    EXPECT_EQ(back.doors[i].opening, p.truth.doors[i].opening);
    EXPECT_EQ(back.doors[i].anchor_px, p.truth.doors[i].anchor_px);
  }
  for (size_t i = 0; i < back.landmarks.size(); ++i) EXPECT_EQ(back.landmarks[i].door_id, p.truth.landmarks[i].door_id);
  // Strictness still holds for the added fields.
  std::string bad = PlanTruthToJson(p.truth);
  bad.replace(bad.find("\"into_"), 6, "\"sidew");
  EXPECT_THROW(PlanTruthFromJson(bad, "bad.json"), wf::InputError);
}

TEST(PlanGenerator, SnapshotHomographyMapsLabelsOntoText) {
  for (unsigned seed : {4u, 9u}) {
    const GeneratedPlan p = GeneratePlan(Options(seed, seed == 4 ? "L" : "double", 25, "solid", true));
    ASSERT_TRUE(p.truth.H_snapshot_plan.has_value());
    EXPECT_NE(Png(p.image), Png(p.clean));
    cv::Mat gray;
    cv::cvtColor(p.image, gray, cv::COLOR_BGR2GRAY);
    const Eigen::Matrix3d& H = *p.truth.H_snapshot_plan;
    int dark = 0;
    for (const Room& r : p.truth.rooms) {
      const Eigen::Vector3d q = H * Eigen::Vector3d(r.label_px.x(), r.label_px.y(), 1.0);
      const int u = int(std::lround(q.x() / q.z())), v = int(std::lround(q.y() / q.z()));
      ASSERT_TRUE(u > 20 && v > 20 && u < gray.cols - 20 && v < gray.rows - 20);
      double lo, hi;
      cv::minMaxLoc(gray(cv::Rect(u - 3, v - 3, 7, 7)), &lo);
      cv::minMaxLoc(gray(cv::Rect(u - 20, v - 20, 41, 41)), nullptr, &hi);
      if (lo < 0.55 * hi) ++dark;
      // A mapping shifted by 15 px lands on paper in most cases; the real one on ink in all.
    }
    EXPECT_EQ(dark, static_cast<int>(p.truth.rooms.size()));
  }
}

// The geometry (walls, doors, room outlines) as text, hashed (FNV-1a 64): a fingerprint of a plan.
uint64_t GeometryDigest(const PlanTruth& t) {
  std::string text;
  char b[160];
  for (const WallSegment& w : t.walls) {
    std::snprintf(b, sizeof(b), "w %.1f %.1f %.1f %.1f %.1f\n", w.p0_px.x(), w.p0_px.y(), w.p1_px.x(), w.p1_px.y(),
                  w.thickness_px);
    text += b;
  }
  for (const Door& d : t.doors) {
    std::snprintf(b, sizeof(b), "d %.1f %.1f %.1f %.1f %d %d %s\n", d.hinge_px.x(), d.hinge_px.y(), d.latch_px.x(),
                  d.latch_px.y(), d.double_leaf ? 1 : 0, static_cast<int>(d.opening), d.room.c_str());
    text += b;
  }
  for (const Room& r : t.rooms) {
    for (const Eigen::Vector2d& p : r.polygon_px) {
      std::snprintf(b, sizeof(b), "r %s %.1f %.1f\n", r.label.c_str(), p.x(), p.y());
      text += b;
    }
  }
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The options added later (symmetric, blank_corridor_m) leave every existing plan as it was: the
// shipped scenarios' worlds (seed 2 in every layout) and a few others have the geometry they had
// before those options existed (digests taken from the generator of commit 63df5fe).
TEST(PlanGenerator, DefaultPlansAreUnchangedByLaterOptions) {
  struct Case {
    unsigned seed;
    const char* layout;
    int rooms;
    const char* style;
    uint64_t digest;
  };
  const Case cases[] = {
      {2, "double", 20, "solid", 10522814681562882884ull}, {2, "loop", 20, "solid", 11425684160192212356ull},
      {2, "L", 20, "solid", 15615861193062714313ull},      {11, "T", 24, "double", 16829385342348227079ull},
      {5, "double", 33, "double", 12465410629967176984ull}, {3, "double", 10, "solid", 2408298527027579484ull},
  };
  for (const Case& c : cases) {
    const GeneratedPlan p = GeneratePlan(Options(c.seed, c.layout, c.rooms, c.style));
    EXPECT_EQ(GeometryDigest(p.truth), c.digest) << c.seed << " " << c.layout << " " << c.rooms << " " << c.style;
  }
}

// How many walls, doors and room outlines of `t` have no counterpart under the half turn about the
// plan's centre (end points within `tol_px`, same thickness or leaf count).
int UnmatchedUnderHalfTurn(const PlanTruth& t, double tol_px = 2.0) {
  const Eigen::Vector2d c(0.5 * (t.image_width - 1), 0.5 * (t.image_height - 1));
  const auto turn = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d { return 2 * c - p; };
  const auto same_pair = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& x,
                             const Eigen::Vector2d& y) {
    return ((a - x).norm() <= tol_px && (b - y).norm() <= tol_px) || ((a - y).norm() <= tol_px && (b - x).norm() <= tol_px);
  };
  int unmatched = 0;
  for (const WallSegment& w : t.walls) {
    bool found = false;
    for (const WallSegment& v : t.walls) {
      found = found || (v.thickness_px == w.thickness_px && same_pair(turn(w.p0_px), turn(w.p1_px), v.p0_px, v.p1_px));
    }
    unmatched += !found;
  }
  for (const Door& d : t.doors) {
    bool found = false;
    for (const Door& e : t.doors) {
      found = found || (e.double_leaf == d.double_leaf && same_pair(turn(d.hinge_px), turn(d.latch_px), e.hinge_px, e.latch_px));
    }
    unmatched += !found;
  }
  for (const Room& r : t.rooms) {  // rectangles: opposite corners
    bool found = false;
    for (const Room& q : t.rooms) found = found || same_pair(turn(r.polygon_px[0]), turn(r.polygon_px[2]), q.polygon_px[2], q.polygon_px[0]);
    unmatched += !found;
  }
  return unmatched;
}

// A symmetric corridor is its own half turn: the walls and doors alone cannot tell its two walking
// directions apart (only the numbers can: every label is different). Without the option it is not.
TEST(PlanGenerator, SymmetricCorridorIsItsOwnHalfTurn) {
  for (unsigned seed : {2u, 5u, 13u}) {
    for (const std::string style : {"solid", "double"}) {
      for (int rooms : {10, 20, 36}) {
        PlanGeneratorOptions o = Options(seed, "double", rooms, style);
        o.symmetric = true;
        const GeneratedPlan p = GeneratePlan(o);
        CheckTruth(p, o);
        SCOPED_TRACE("seed " + std::to_string(seed) + " " + style + " " + std::to_string(rooms));
        EXPECT_EQ(UnmatchedUnderHalfTurn(p.truth), 0);
        EXPECT_GT(p.truth.walls.size(), 20u);
        int exits = 0;
        for (const Landmark& l : p.truth.landmarks) exits += l.kind == "EXIT";
        EXPECT_EQ(exits, 2);
        o.symmetric = false;
        EXPECT_GT(UnmatchedUnderHalfTurn(GeneratePlan(o).truth), 5);
      }
    }
  }
}

// The corridor's axis (0: x, 1: y) and the along-axis extent [lo, hi] of each door that opens onto it.
int CorridorAxis(const PlanTruth& t) {
  const auto& c = t.corridors.front();
  const Eigen::Vector2d size = (c[2] - c[0]).cwiseAbs();
  return size.x() > size.y() ? 0 : 1;
}

// The longest stretch of the corridor between two consecutive doors (on either side), in pixels along
// the corridor's axis, and where it lies.
double LongestDoorlessStretch(const PlanTruth& t, double* from, double* to) {
  const int axis = CorridorAxis(t);
  std::vector<std::pair<double, double>> spans;
  for (const Door& d : t.doors) {
    spans.push_back({std::min(d.hinge_px[axis], d.latch_px[axis]), std::max(d.hinge_px[axis], d.latch_px[axis])});
  }
  std::sort(spans.begin(), spans.end());
  double best = 0, reach = spans.front().second;
  for (size_t i = 1; i < spans.size(); ++i) {
    if (spans[i].first - reach > best) best = spans[i].first - reach, *from = reach, *to = spans[i].first;
    reach = std::max(reach, spans[i].second);
  }
  return best;
}

// A blank corridor: along a stretch at least as long as asked no door opens on either side, and both
// corridor walls run unbroken along it. The same floor without the option has no such stretch.
TEST(PlanGenerator, BlankCorridorStretchHasNoDoors) {
  for (unsigned seed : {2u, 7u, 21u}) {
    for (double blank_m : {12.0, 20.0}) {
      PlanGeneratorOptions o = Options(seed, "double", 20, seed == 7 ? "double" : "solid");
      o.blank_corridor_m = blank_m;
      const GeneratedPlan p = GeneratePlan(o);
      CheckTruth(p, o);
      const PlanTruth& t = p.truth;
      SCOPED_TRACE("seed " + std::to_string(seed) + " blank " + std::to_string(blank_m));
      double from = 0, to = 0;
      const double stretch_m = LongestDoorlessStretch(t, &from, &to) * t.scale_m_per_px;
      EXPECT_GE(stretch_m, blank_m);
      EXPECT_LT(stretch_m, blank_m + 8.0);  // the stretch, plus at most part of a room at each end
      const int axis = CorridorAxis(t);
      const auto& c = t.corridors.front();
      const double side0 = std::min(c[0][1 - axis], c[2][1 - axis]), side1 = std::max(c[0][1 - axis], c[2][1 - axis]);
      int open = 0, samples = 0;
      for (double u = from + 2; u <= to - 2; u += 1.0) {
        for (double v : {side0, side1}) {
          Eigen::Vector2d q;
          q[axis] = u;
          q[1 - axis] = v;
          open += !InAnyWall(t, q);
          ++samples;
        }
      }
      EXPECT_GT(samples, 2 * blank_m / t.scale_m_per_px - 10);
      EXPECT_EQ(open, 0);
      o.blank_corridor_m = 0;
      double f2, t2;
      EXPECT_LT(LongestDoorlessStretch(GeneratePlan(o).truth, &f2, &t2) * t.scale_m_per_px, 12.0);
    }
  }
}

// A wall drawn over a door: the gap is closed with ink no thicker than the wall it sits in, the swing
// arc is painted out, and the truth (the building) keeps the door.
TEST(PlanGenerator, WallOverDoorClosesTheGapOnThePlanOnly) {
  const GeneratedPlan p = GeneratePlan(Options(2, "double", 20, "solid"));
  const std::string before_truth = PlanTruthToJson(p.truth);
  cv::Mat img = p.clean.clone();
  const Room* room = p.truth.FindRoom("603");
  ASSERT_NE(room, nullptr);
  const Door* door = p.truth.FindDoor(room->door_id);
  ASSERT_NE(door, nullptr);
  const double t = DoorWallThickness(p.truth, *door);
  EXPECT_LT(t, p.truth.walls.front().thickness_px);  // an interior wall, thinner than the outline
  DrawWallOverDoor(p.truth, *door, img);
  EXPECT_EQ(PlanTruthToJson(p.truth), before_truth);
  cv::Mat g0, g1;
  cv::cvtColor(p.clean, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(img, g1, cv::COLOR_BGR2GRAY);
  const Eigen::Vector2d along = (door->latch_px - door->hinge_px).normalized(), across(-along.y(), along.x());
  const auto at = [](const cv::Mat& g, const Eigen::Vector2d& q) {
    return g.at<uchar>(int(std::lround(q.y())), int(std::lround(q.x())));
  };
  int closed = 0, open_before = 0, thin = 0, n = 0;
  for (double f = 0.1; f <= 0.9; f += 0.1, ++n) {
    const Eigen::Vector2d q = door->hinge_px + f * (door->latch_px - door->hinge_px);
    open_before += at(g0, q) > 200;
    closed += at(g1, q) < 60;
    for (double side : {-1.0, 1.0}) thin += at(g1, q + side * (0.5 * t + 2) * across) > 200;
  }
  EXPECT_EQ(open_before, n);
  EXPECT_EQ(closed, n);
  EXPECT_EQ(thin, 2 * n);
  // The leaf and arc (ink within the door's reach on either side of the wall line, between the jambs)
  // are gone.
  int arc_ink_before = 0, arc_ink_after = 0;
  const int reach = static_cast<int>(door->width_px);
  for (int y = -reach; y <= reach; ++y) {
    for (int x = -reach; x <= reach; ++x) {
      const Eigen::Vector2d q = door->hinge_px + Eigen::Vector2d(x, y);
      const double u = (q - door->hinge_px).dot(along), v = std::abs((q - door->hinge_px).dot(across));
      if (v < 0.5 * t + 2 || (q - door->hinge_px).norm() > door->width_px + 2) continue;
      if (u < -1 || u > door->width_px + 1) continue;  // between the jambs: no side wall there
      arc_ink_before += at(g0, q) < 128;
      arc_ink_after += at(g1, q) < 128;
    }
  }
  EXPECT_GT(arc_ink_before, 10);
  EXPECT_EQ(arc_ink_after, 0);
}

TEST(PlanGeneratorOptions, ValidationNamesTheField) {
  auto message = [](PlanGeneratorOptions o) {
    try {
      o.Validate();
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlanGeneratorOptions o;
  EXPECT_EQ(message(o), "no error");
  o.rooms = 5;
  EXPECT_EQ(message(o), "plan.rooms = 5: must be in [10, 60]");
  o = {};
  o.rooms = 61;
  EXPECT_EQ(message(o), "plan.rooms = 61: must be in [10, 60]");
  o = {};
  o.layout = "U";
  EXPECT_EQ(message(o), "plan.layout = \"U\": must be one of double, L, T, loop");
  o = {};
  o.wall_style = "dashed";
  EXPECT_EQ(message(o), "plan.wall_style = \"dashed\": must be solid or double");
  o = {};
  o.scale_m_per_px = 0;
  EXPECT_EQ(message(o), "plan.scale_m_per_px = 0: must be in [0.02, 0.1]");
  o = {};
  o.floor = 0;
  EXPECT_EQ(message(o), "plan.floor = 0: must be in [1, 99]");
  o = {};
  o.symmetric = true;
  o.layout = "L";
  EXPECT_EQ(message(o), "plan.symmetric = on: only with plan.layout = \"double\" (got \"L\")");
  o = {};
  o.symmetric = true;
  o.rooms = 21;
  EXPECT_EQ(message(o), "plan.symmetric = on: needs an even plan.rooms, half on each side (got 21)");
  o = {};
  o.blank_corridor_m = -1;
  EXPECT_EQ(message(o), "plan.blank_corridor_m = -1: must be in [0, 60]");
  o = {};
  o.blank_corridor_m = 20;
  o.layout = "loop";
  EXPECT_EQ(message(o), "plan.blank_corridor_m = 20: only with plan.layout = \"double\" (got \"loop\")");
  o = {};
  o.blank_corridor_m = 20;
  o.symmetric = true;
  EXPECT_EQ(message(o), "plan.blank_corridor_m = 20: not with plan.symmetric = on (give one or the other)");
  o = {};
  o.rooms = 9;
  EXPECT_THROW(GeneratePlan(o), wf::InputError);
}

}  // namespace
}  // namespace worlds
