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

namespace internal {

// Cephes' atan (S. Moshier): the ratio is reduced to [0, 1] by swapping the legs, then to
// |t| <= tan(pi/8) by atan z = pi/4 + atan((z - 1) / (z + 1)); a rational P(t^2)/Q(t^2) of degree
// 4/5 gives atan t to about 1 ulp. The pi/2 and pi/4 constants carry their low bits (kMoreBits) so
// the reconstruction loses nothing. Tested against std::atan2 in tests/navstack_fw.
double FastAtan2(double y, double x) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kPiOver2 = std::numbers::pi / 2;
  constexpr double kPiOver4 = std::numbers::pi / 4;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // pi/2 - double(pi/2)
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  if (!(den > 0) || !std::isfinite(den)) return std::atan2(y, x);  // zeros, inf, NaN
  const double z = num / den;  // [0, 1]
  double t = z, a = 0.0;
  if (z > 0.41421356237309504880) {  // tan(pi/8)
    t = (z - 1.0) / (z + 1.0);
    a = kPiOver4 + 0.5 * kMoreBits;
  }
  const double zz = t * t;
  const double p = (((-8.750608600031904122785e-1 * zz - 1.615753718733365076637e1) * zz -
                     7.500855792314704667340e1) * zz - 1.228866684490136173410e2) * zz -
                   6.485021904942025371773e1;
  const double q = ((((zz + 2.485846490142306297962e1) * zz + 1.650270098316988542046e2) * zz +
                     4.328810604912902668951e2) * zz + 4.853903996359136964868e2) * zz +
                   1.945506571482613964425e2;
  a += t + t * zz * p / q;
  if (swap) a = (kPiOver2 - a) + kMoreBits;
  if (x < 0) a = (kPi - a) + 2.0 * kMoreBits;
  return std::signbit(y) ? -a : a;
}

}  // namespace internal

namespace {

// theta - psi for theta in (-pi, pi] and psi in [-pi, pi] (atan2's range), wrapped to (-pi, pi]
// with one correction instead of WrapAngle's fmod.
double WrapDifference(double theta, double psi) {
  constexpr double kPi = std::numbers::pi;
  double d = theta - psi;
  if (d > kPi) {
    d -= 2.0 * kPi;
  } else if (d <= -kPi) {
    d += 2.0 * kPi;
  }
  return d;
}

}  // namespace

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
  const Eigen::Vector2d to_goal = goal_m - state.position_m;
  return Acceleration(state, to_goal, to_goal.norm(), obstacles);
}

// The hot loop of every use (avatar, prediction): one sqrt and one atan2 per goal and obstacle, one
// exp for both obstacle decays. The heading lies in (-pi, pi] after every Step, so differences need
// one correction (WrapDifference); a heading set from outside is wrapped once here.
double FajenWarrenModel::Acceleration(const WalkerState& state, const Eigen::Vector2d& to_goal,
                                      double d_g, std::span<const Obstacle> obstacles) const {
  const FajenWarrenOptions& o = options_;
  const double theta = WrapAngle(state.heading_rad);
  double acc = -o.b * state.heading_rate_rad_s;
  // Inside the tolerance the goal's bearing is meaningless; the walker only damps its turning.
  if (d_g > o.goal_tolerance_m) {
    const double psi_g = internal::FastAtan2(to_goal.y(), to_goal.x());
    acc -= GoalStiffness(d_g) * WrapDifference(theta, psi_g);
  }
  const double x = state.position_m.x(), y = state.position_m.y();
  for (const Obstacle& ob : obstacles) {
    const double dx = ob.position_m.x() - x, dy = ob.position_m.y() - y;
    const double centre = std::sqrt(dx * dx + dy * dy);
    if (centre <= 0) continue;
    const double d_o = std::max(0.0, centre - ob.radius_m);
    const double diff = WrapDifference(theta, internal::FastAtan2(dy, dx));
    acc += o.k_o * diff * std::exp(-o.c3 * std::abs(diff) - o.c4 * d_o);
  }
  return acc;
}

bool FajenWarrenModel::Step(WalkerState& state, const Eigen::Vector2d& goal_m,
                            std::span<const Obstacle> obstacles, bool stop) const {
  return Step(state, goal_m, obstacles, stop, 1.0);
}

bool FajenWarrenModel::Step(WalkerState& state, const Eigen::Vector2d& goal_m,
                            std::span<const Obstacle> obstacles, bool stop,
                            double speed_scale) const {
  // Semi-implicit (symplectic) Euler: the rate is updated first and the new rate moves the heading.
  // For the linearised goal term it is stable for dt < 2/sqrt(k) and damps like the continuous
  // system at 100 Hz; the obstacle term is a bounded repulsion, so no adaptive step is needed.
  const double dt = options_.step_s;
  const Eigen::Vector2d to_goal = goal_m - state.position_m;
  const double d_g = to_goal.norm();
  state.heading_rate_rad_s += dt * Acceleration(state, to_goal, d_g, obstacles);
  state.heading_rad = WrapAngle(state.heading_rad + dt * state.heading_rate_rad_s);
  state.speed_mps = stop ? 0.0 : std::clamp(speed_scale, 0.0, 1.0) * SpeedAt(d_g);
  state.position_m += dt * state.speed_mps *
                      Eigen::Vector2d(std::cos(state.heading_rad), std::sin(state.heading_rad));
  return (goal_m - state.position_m).squaredNorm() <=
         options_.goal_tolerance_m * options_.goal_tolerance_m;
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
