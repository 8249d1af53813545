#include "navstack/fajen_warren.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "common/error.h"

namespace navstack {
namespace {

void Require(bool ok, const char* prefix, const char* field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << prefix << "." << field << " = " << value << ": must be " << expected;
  throw wf::InputError(msg.str());
}

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

double WrapAngle(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  a -= kPi;  // now in [-pi, pi)
  return a == -kPi ? kPi : a;
}

void FajenWarrenOptions::Validate() const {
  constexpr const char* p = "fajen_warren";
  Require(Finite(b) && b > 0, p, "b", b, "> 0");
  Require(Finite(k_g) && k_g > 0, p, "k_g", k_g, "> 0");
  Require(Finite(c1) && c1 >= 0, p, "c1", c1, ">= 0");
  Require(Finite(c2) && c2 >= 0, p, "c2", c2, ">= 0");
  Require(Finite(k_o) && k_o >= 0, p, "k_o", k_o, ">= 0");
  Require(Finite(c3) && c3 > 0, p, "c3", c3, "> 0");
  Require(Finite(c4) && c4 >= 0, p, "c4", c4, ">= 0");
  Require(Finite(speed_mps) && speed_mps > 0 && speed_mps <= 3, p, "speed_mps", speed_mps,
          "in (0, 3]");
  Require(Finite(min_speed_mps) && min_speed_mps > 0 && min_speed_mps <= speed_mps, p,
          "min_speed_mps", min_speed_mps, "in (0, speed_mps]");
  Require(Finite(slow_down_m) && slow_down_m >= 0, p, "slow_down_m", slow_down_m, ">= 0");
  Require(Finite(goal_tolerance_m) && goal_tolerance_m > 0, p, "goal_tolerance_m",
          goal_tolerance_m, "> 0");
  Require(Finite(step_s) && step_s > 0 && step_s <= 0.01, p, "step_s", step_s, "in (0, 0.01]");
}

FajenWarrenModel::FajenWarrenModel(const FajenWarrenOptions& options) : options_(options) {
  options_.Validate();
}

double FajenWarrenModel::GoalStiffness(double goal_distance_m) const {
  return options_.k_g * (std::exp(-options_.c1 * goal_distance_m) + options_.c2);
}

double FajenWarrenModel::SpeedAt(double goal_distance_m) const {
  const FajenWarrenOptions& o = options_;
  if (goal_distance_m <= o.goal_tolerance_m) return 0.0;
  if (o.slow_down_m <= 0 || goal_distance_m >= o.slow_down_m) return o.speed_mps;
  return std::max(o.min_speed_mps, o.speed_mps * goal_distance_m / o.slow_down_m);
}

double FajenWarrenModel::HeadingAcceleration(const WalkerState& state, const Eigen::Vector2d& goal_m,
                                             std::span<const Obstacle> obstacles) const {
  const FajenWarrenOptions& o = options_;
  const double theta = state.heading_rad;
  double acc = -o.b * state.heading_rate_rad_s;
  const Eigen::Vector2d to_goal = goal_m - state.position_m;
  const double d_g = to_goal.norm();
  // Inside the tolerance the goal's bearing is meaningless; the walker only damps its turning.
  if (d_g > o.goal_tolerance_m) {
    const double psi_g = std::atan2(to_goal.y(), to_goal.x());
    acc -= GoalStiffness(d_g) * WrapAngle(theta - psi_g);
  }
  for (const Obstacle& ob : obstacles) {
    const Eigen::Vector2d to_ob = ob.position_m - state.position_m;
    const double centre = to_ob.norm();
    if (centre <= 0) continue;
    const double d_o = std::max(0.0, centre - ob.radius_m);
    const double diff = WrapAngle(theta - std::atan2(to_ob.y(), to_ob.x()));
    acc += o.k_o * diff * std::exp(-o.c3 * std::abs(diff) - o.c4 * d_o);
  }
  return acc;
}

bool FajenWarrenModel::Step(WalkerState& state, const Eigen::Vector2d& goal_m,
                            std::span<const Obstacle> obstacles, bool stop) const {
  // Semi-implicit (symplectic) Euler: the rate is updated first and the new rate moves the heading.
  // For the linearised goal term it is stable for dt < 2/sqrt(k) and damps like the continuous
  // system at 100 Hz; the obstacle term is a bounded repulsion, so no adaptive step is needed.
  const double dt = options_.step_s;
  const double d_g = (goal_m - state.position_m).norm();
  state.heading_rate_rad_s += dt * HeadingAcceleration(state, goal_m, obstacles);
  state.heading_rad = WrapAngle(state.heading_rad + dt * state.heading_rate_rad_s);
  state.speed_mps = stop ? 0.0 : SpeedAt(d_g);
  state.position_m += dt * state.speed_mps *
                      Eigen::Vector2d(std::cos(state.heading_rad), std::sin(state.heading_rad));
  return (goal_m - state.position_m).norm() <= options_.goal_tolerance_m;
}

void PredictionOptions::Validate() const {
  constexpr const char* p = "prediction";
  Require(Finite(max_duration_s) && max_duration_s > 0 && max_duration_s <= 600, p,
          "max_duration_s", max_duration_s, "in (0, 600]");
  Require(Finite(max_length_m) && max_length_m > 0, p, "max_length_m", max_length_m, "> 0");
  Require(Finite(body_radius_m) && body_radius_m >= 0, p, "body_radius_m", body_radius_m, ">= 0");
  Require(Finite(cue_look_ahead_m) && cue_look_ahead_m > 0, p, "cue_look_ahead_m",
          cue_look_ahead_m, "> 0");
  Require(sample_every_steps >= 1 && sample_every_steps <= 1000, p, "sample_every_steps",
          sample_every_steps, "in [1, 1000]");
}

PathPrediction PredictPath(const FajenWarrenModel& model, const WalkerState& start,
                           const Eigen::Vector2d& goal_m, std::span<const Obstacle> obstacles,
                           const PredictionOptions& options) {
  options.Validate();
  PathPrediction out;
  out.path_m.push_back(start.position_m);
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  const double dt = model.options().step_s;
  const long max_steps = static_cast<long>(std::ceil(options.max_duration_s / dt));
  WalkerState s = start;
  bool cue_set = false;
  auto clearance = [&](const Eigen::Vector2d& p) {
    double c = std::numeric_limits<double>::infinity();
    for (const Obstacle& ob : obstacles) {
      c = std::min(c, (ob.position_m - p).norm() - ob.radius_m - options.body_radius_m);
    }
    return c;
  };
  out.min_clearance_m = clearance(s.position_m);
  long step = 0;
  while (true) {
    const Eigen::Vector2d before = s.position_m;
    const bool reached = model.Step(s, goal_m, obstacles);
    ++step;
    out.length_m += (s.position_m - before).norm();
    out.duration_s = step * dt;
    if (!obstacles.empty()) out.min_clearance_m = std::min(out.min_clearance_m, clearance(s.position_m));
    if (!cue_set && out.length_m >= options.cue_look_ahead_m) {
      const Eigen::Vector2d d = s.position_m - start.position_m;
      out.cue_heading_rad = std::atan2(d.y(), d.x());
      cue_set = true;
    }
    bool done = true;
    if (reached) {
      out.status = PathPrediction::Status::kReachedGoal;
    } else if (out.min_clearance_m < 0) {
      out.status = PathPrediction::Status::kCollided;
    } else if (step >= max_steps || out.length_m >= options.max_length_m) {
      out.status = PathPrediction::Status::kGaveUp;
    } else {
      done = false;
    }
    if (done || step % options.sample_every_steps == 0) out.path_m.push_back(s.position_m);
    if (done) break;
  }
  if (!cue_set) {
    const Eigen::Vector2d d = out.path_m.back() - start.position_m;
    out.cue_heading_rad =
        d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : WrapAngle(start.heading_rad);
  }
  return out;
}

}  // namespace navstack
