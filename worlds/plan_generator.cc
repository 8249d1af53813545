#include "worlds/plan_generator.h"

#include <random>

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

}  // namespace worlds
