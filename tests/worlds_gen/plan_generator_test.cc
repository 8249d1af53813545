// The floor-plan generator: determinism, room counts and labels, geometric consistency of the truth
// (door gaps in walls, anchors in corridors, a connected graph in free space), strict JSON round trips,
// the snapshot homography, and option validation.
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
  o.rooms = 9;
  EXPECT_THROW(GeneratePlan(o), wf::InputError);
}

}  // namespace
}  // namespace worlds
