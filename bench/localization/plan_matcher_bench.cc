// The plan matcher (navstack/localization/plan_matcher.h): building the grids, a match while
// tracking (window +-1 m, +-20 degrees, 5 cm cells, a half view of a few hundred points) and a
// global search over the whole plan, on two plans:
//   generated  worlds::GeneratePlan (double-loaded corridor, 20 rooms, 0.05 m/px): the map is the
//              image's dark ink, the scans are cast against the truth's walls (a pixel off the ink)
//   cmuq_cs    the CMU-Q CS corridor sheet (1275 x 3141 px at 0.02 m/px, 25 x 63 m): map and scans
//              both from its ink (the matcher's cost on a real sheet's size and clutter)
// Counters: points per scan, candidates scored and their share of the window's finest candidates,
// mean position and heading error from the pose the scan was cast at, and the share of matches
// within 0.1 m and 1 degree (tracking) or 0.25 m and 3 degrees (global).
//
//   taskset -c 0 build/bench/plan_matcher_bench --benchmark_out=plan_matcher.json \
//       --benchmark_out_format=json
//
// cmuq_cs skips with a message when ../shared/data/floorplans_cmuq is absent. PLAN_BENCH_VERBOSE=1
// prints each tracking match's error, its score and the score at the true pose.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navstack/localization/plan_matcher.h"
#include "worlds/plan_generator.h"

namespace {

using navstack::Pose2;
constexpr double kPi = std::numbers::pi;
constexpr double kFovTrack = kPi;  // a half view: the last few frames of a 57-degree camera turning
constexpr int kBeams = 360;
constexpr double kRangeM = 5.0;  // Kinect v1's useful depth

struct PlanCase {
  std::string skip;   // why it is absent
  cv::Mat map_mask;   // what the matcher's grid is built from
  cv::Mat scan_mask;  // what scans are cast against
  double m_per_px = 0;
  std::vector<Pose2> poses;
  std::unique_ptr<navstack::PlanMatcher> matcher;
};

cv::Mat Ink(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return grey < 128;
}

std::unique_ptr<navstack::PlanMatcher> MakeMatcher(const cv::Mat& mask, double m_per_px) {
  return std::make_unique<navstack::PlanMatcher>(navstack::PlanGrid(mask, m_per_px));
}

const PlanCase& Generated() {
  static const PlanCase c = [] {
    PlanCase p;
    worlds::PlanGeneratorOptions o;
    o.seed = 5;
    o.layout = "double";
    o.rooms = 20;
    const worlds::GeneratedPlan plan = worlds::GeneratePlan(o);
    p.m_per_px = plan.truth.scale_m_per_px;
    p.map_mask = Ink(plan.clean);
    p.scan_mask = cv::Mat(plan.clean.size(), CV_8UC1, cv::Scalar(0));
    for (const worlds::WallSegment& w : plan.truth.walls) {
      const Eigen::Vector2d d = (w.p1_px - w.p0_px).normalized();
      const Eigen::Vector2d h = Eigen::Vector2d(-d.y(), d.x()) * (0.5 * w.thickness_px);
      const Eigen::Vector2d corners[] = {w.p0_px + h, w.p1_px + h, w.p1_px - h, w.p0_px - h};
      std::vector<cv::Point> quad;
      for (const Eigen::Vector2d& q : corners) {
        quad.emplace_back(static_cast<int>(std::lround(q.x())),
                          static_cast<int>(std::lround(q.y())));
      }
      cv::fillConvexPoly(p.scan_mask, quad, cv::Scalar(255));
    }
    const size_t n = plan.truth.graph_nodes.size();
    for (size_t i = 0; i < 16 && n > 0; ++i) {
      const Eigen::Vector2d xy = plan.truth.PixelToWorld(plan.truth.graph_nodes[i * n / 16 % n].px);
      p.poses.push_back({xy.x() + 0.1, xy.y() - 0.1, std::remainder(0.7 * i, 2 * kPi)});
    }
    p.matcher = MakeMatcher(p.map_mask, p.m_per_px);
    return p;
  }();
  return c;
}

const PlanCase& CmuqCs() {
  static const PlanCase c = [] {
    PlanCase p;
    const std::filesystem::path path = std::filesystem::path(WAYFINDER_SOURCE_DIR) /
                                       "../shared/data/floorplans_cmuq/CS-corridor-labelled.png";
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      p.skip = "plan absent: " + path.string();
      return p;
    }
    p.m_per_px = 0.02;
    p.map_mask = Ink(image);
    p.scan_mask = p.map_mask;
    // Poses in free space at least 0.5 m from any ink whose half view sees 150 points or more.
    cv::Mat dist;
    cv::distanceTransform(p.map_mask == 0, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    std::mt19937 rng(11);
    for (int tries = 0; tries < 20000 && p.poses.size() < 16; ++tries) {
      const int u = static_cast<int>(rng() % image.cols), v = static_cast<int>(rng() % image.rows);
      if (dist.at<float>(v, u) * p.m_per_px < 0.5) continue;
      const Pose2 pose{u * p.m_per_px, (image.rows - 1 - v) * p.m_per_px,
                       std::remainder(0.7 * p.poses.size(), 2 * kPi)};
      if (navstack::RayCastScan(p.scan_mask, p.m_per_px, pose, kFovTrack, kBeams, kRangeM)
              .points_m.size() < 150) {
        continue;
      }
      p.poses.push_back(pose);
    }
    p.matcher = MakeMatcher(p.map_mask, p.m_per_px);
    return p;
  }();
  return c;
}

const PlanCase& CaseOf(int index) { return index == 0 ? Generated() : CmuqCs(); }

double AngleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

struct Tally {
  double points = 0, scored = 0, total = 0, err_m = 0, err_rad = 0, within = 0, ambiguity = 0;
  long n = 0;
  void Add(const navstack::PlanScan& scan, const navstack::PlanMatch& r, const Pose2& truth,
           double tol_m, double tol_rad) {
    const double e = std::hypot(r.pose.x_m - truth.x_m, r.pose.y_m - truth.y_m);
    const double a = AngleDiff(r.pose.theta_rad, truth.theta_rad);
    points += scan.points_m.size();
    scored += r.candidates_scored;
    total += r.candidates_total;
    err_m += e;
    err_rad += a;
    within += (r.found && e <= tol_m && a <= tol_rad) ? 1 : 0;
    ambiguity += r.score > 0 ? r.runner_up_score / r.score : 0;
    ++n;
  }
  void Report(benchmark::State& state) const {
    if (n == 0) return;
    state.counters["points"] = points / n;
    state.counters["candidates"] = scored / n;
    state.counters["scored_pct"] = 100 * scored / total;
    state.counters["err_m"] = err_m / n;
    state.counters["err_deg"] = err_rad / n * 180 / kPi;
    state.counters["within_pct"] = 100 * within / n;
  }
};

void BM_Build(benchmark::State& state) {
  const PlanCase& c = CaseOf(static_cast<int>(state.range(0)));
  if (!c.skip.empty()) {
    state.SkipWithError(c.skip.c_str());
    return;
  }
  for (auto _ : state) {
    const navstack::PlanMatcher m(navstack::PlanGrid(c.map_mask, c.m_per_px));
    benchmark::DoNotOptimize(m.MaxPooled(7, 0, 0));
  }
  state.counters["cells"] =
      static_cast<double>(c.matcher->grid().cols()) * c.matcher->grid().rows();
}
BENCHMARK(BM_Build)->Arg(0)->Arg(1)->ArgName("plan")->Unit(benchmark::kMillisecond);

// Scans are cast outside the timed region; each iteration matches the next pose's scan from a prior
// 0.78 m and 8 degrees off.
void Track(benchmark::State& state, bool exhaustive) {
  const PlanCase& c = CaseOf(static_cast<int>(state.range(0)));
  if (!c.skip.empty()) {
    state.SkipWithError(c.skip.c_str());
    return;
  }
  std::vector<navstack::PlanScan> scans;
  for (const Pose2& p : c.poses) {
    scans.push_back(navstack::RayCastScan(c.scan_mask, c.m_per_px, p, kFovTrack, kBeams, kRangeM));
  }
  const navstack::SearchWindow window{1.0, 20 * kPi / 180};
  Tally t;
  size_t i = 0;
  for (auto _ : state) {
    const Pose2& truth = c.poses[i % c.poses.size()];
    const Pose2 prior{truth.x_m - 0.6, truth.y_m + 0.5, truth.theta_rad - 8 * kPi / 180};
    const navstack::PlanScan& scan = scans[i % scans.size()];
    const navstack::PlanMatch r = exhaustive ? c.matcher->MatchExhaustive(scan, prior, window, 0.3)
                                             : c.matcher->Match(scan, prior, window, 0.3);
    state.PauseTiming();
    if (std::getenv("PLAN_BENCH_VERBOSE") && i < c.poses.size()) {
      std::fprintf(stderr,
                   "track %zu: truth (%.2f, %.2f, %.3f) err (%.3f, %.3f, %.4f) score %.3f "
                   "at truth %.3f, spread sd (%.3f, %.3f, %.4f)\n",
                   i, truth.x_m, truth.y_m, truth.theta_rad, r.pose.x_m - truth.x_m,
                   r.pose.y_m - truth.y_m,
                   std::remainder(r.pose.theta_rad - truth.theta_rad, 2 * kPi), r.score,
                   c.matcher->Score(scan, truth), std::sqrt(r.spread(0, 0)),
                   std::sqrt(r.spread(1, 1)), std::sqrt(r.spread(2, 2)));
    }
    t.Add(scan, r, truth, 0.1, kPi / 180);
    state.ResumeTiming();
    ++i;
  }
  t.Report(state);
}
void BM_Track(benchmark::State& state) { Track(state, false); }
void BM_TrackExhaustive(benchmark::State& state) { Track(state, true); }
BENCHMARK(BM_Track)->Arg(0)->Arg(1)->ArgName("plan")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackExhaustive)
    ->Arg(0)
    ->ArgName("plan")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(16);

// All-round scans (a walker who turned on the spot), the whole plan, every heading, one mode (the
// bound is the best score) or two (the bound is the runner-up's: what an ambiguity check costs).
void BM_Global(benchmark::State& state) {
  const int modes = static_cast<int>(state.range(1));
  const PlanCase& c = CaseOf(static_cast<int>(state.range(0)));
  if (!c.skip.empty()) {
    state.SkipWithError(c.skip.c_str());
    return;
  }
  std::vector<navstack::PlanScan> scans;
  for (const Pose2& p : c.poses) {
    scans.push_back(navstack::RayCastScan(c.scan_mask, c.m_per_px, p, 2 * kPi, kBeams, kRangeM));
  }
  Tally t;
  size_t i = 0;
  for (auto _ : state) {
    const navstack::PlanScan& scan = scans[i % scans.size()];
    const navstack::PlanMatch r = c.matcher->MatchGlobal(scan, 0.3, modes);
    state.PauseTiming();
    t.Add(scan, r, c.poses[i % c.poses.size()], 0.25, 3 * kPi / 180);
    state.ResumeTiming();
    ++i;
  }
  t.Report(state);
  if (modes > 1) state.counters["runner_up_ratio"] = t.n ? t.ambiguity / t.n : 0;
}
BENCHMARK(BM_Global)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"plan", "modes"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(16);

}  // namespace

BENCHMARK_MAIN();
