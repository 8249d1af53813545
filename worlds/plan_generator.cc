#include "worlds/plan_generator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/num.h"
#include "worlds/plan_drawing.h"
#include "worlds/plan_layout.h"

namespace worlds {
namespace {

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

using wf::Num;

}  // namespace

void PlanGeneratorOptions::Validate() const {
  if (layout != "double" && layout != "L" && layout != "T" && layout != "loop") {
    throw wf::InputError("plan.layout = " + Quoted(layout) + ": must be one of double, L, T, loop");
  }
  if (rooms < 10 || rooms > 60) {
    throw wf::InputError("plan.rooms = " + std::to_string(rooms) + ": must be in [10, 60]");
  }
  if (wall_style != "solid" && wall_style != "double") {
    throw wf::InputError("plan.wall_style = " + Quoted(wall_style) + ": must be solid or double");
  }
  if (!(scale_m_per_px >= 0.02 && scale_m_per_px <= 0.1)) {
    throw wf::InputError("plan.scale_m_per_px = " + Num(scale_m_per_px) + ": must be in [0.02, 0.1]");
  }
  if (floor < 1 || floor > 99) {
    throw wf::InputError("plan.floor = " + std::to_string(floor) + ": must be in [1, 99]");
  }
  if (symmetric && layout != "double") {
    throw wf::InputError("plan.symmetric = on: only with plan.layout = \"double\" (got " + Quoted(layout) + ")");
  }
  if (symmetric && rooms % 2 != 0) {
    throw wf::InputError("plan.symmetric = on: needs an even plan.rooms, half on each side (got " +
                         std::to_string(rooms) + ")");
  }
  if (!(blank_corridor_m >= 0.0 && blank_corridor_m <= 60.0)) {
    throw wf::InputError("plan.blank_corridor_m = " + Num(blank_corridor_m) + ": must be in [0, 60]");
  }
  if (blank_corridor_m > 0.0 && layout != "double") {
    throw wf::InputError("plan.blank_corridor_m = " + Num(blank_corridor_m) + ": only with plan.layout = \"double\" (got " +
                         Quoted(layout) + ")");
  }
  if (blank_corridor_m > 0.0 && symmetric) {
    throw wf::InputError("plan.blank_corridor_m = " + Num(blank_corridor_m) + ": not with plan.symmetric = on (give one or the other)");
  }
}

// One generator drives the whole plan, in a fixed order: layout, drawing, snapshot.
GeneratedPlan GeneratePlan(const PlanGeneratorOptions& options) {
  options.Validate();
  std::mt19937 rng(options.seed);
  const plan_internal::Layout layout = plan_internal::MakeLayout(options, rng);
  GeneratedPlan out;
  out.truth.layout = options.layout;
  out.truth.wall_style = options.wall_style;
  out.truth.seed = options.seed;
  plan_internal::FillTruthGeometry(layout, out.truth);
  out.clean = plan_internal::DrawPlan(layout, options.wall_style == "double", options.floor, rng, out.truth);
  if (options.snapshot) {
    Eigen::Matrix3d H;
    out.image = plan_internal::MakeSnapshot(out.clean, options.floor, options.scale_m_per_px, rng, &H);
    out.truth.H_snapshot_plan = H;
  } else {
    out.image = out.clean;
  }
  out.truth.Validate("generated plan");
  return out;
}

double DoorWallThickness(const PlanTruth& truth, const Door& door) {
  double t = 0;
  for (const WallSegment& w : truth.walls) {
    for (const Eigen::Vector2d& e : {w.p0_px, w.p1_px}) {
      if ((e - door.hinge_px).norm() < 0.5 || (e - door.latch_px).norm() < 0.5) t = std::max(t, w.thickness_px);
    }
  }
  if (t > 0) return t;
  return truth.walls.empty() ? 3.0 : truth.walls.front().thickness_px;
}

void DrawWallOverDoor(const PlanTruth& truth, const Door& door, cv::Mat& image) {
  const auto pt = [](const Eigen::Vector2d& v) { return cv::Point2d(v.x(), v.y()); };
  const auto ink_px = [](double thickness) { return std::max(1, static_cast<int>(std::lround(thickness))); };
  const cv::Scalar ink(25, 25, 25);
  const double thickness = DoorWallThickness(truth, door);
  cv::circle(image, pt(door.hinge_px), static_cast<int>(std::ceil(door.width_px + 3)), cv::Scalar(255, 255, 255), -1);
  const double reach = door.width_px + 3 + thickness;
  for (const WallSegment& w : truth.walls) {
    const Eigen::Vector2d d = w.p1_px - w.p0_px;
    const double u = std::clamp((door.hinge_px - w.p0_px).dot(d) / std::max(1e-9, d.squaredNorm()), 0.0, 1.0);
    if ((w.p0_px + u * d - door.hinge_px).norm() <= reach) {
      cv::line(image, pt(w.p0_px), pt(w.p1_px), ink, ink_px(w.thickness_px));
    }
  }
  cv::line(image, pt(door.hinge_px), pt(door.latch_px), ink, ink_px(thickness));
}

}  // namespace worlds
