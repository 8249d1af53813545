#include "navstack/fajen_warren.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "common/error.h"

#if defined(__x86_64__) && defined(__GLIBC__) && defined(__SSE2__)
#define WF_FW_LIBMVEC 1
#include <emmintrin.h>
#else
#define WF_FW_LIBMVEC 0
#endif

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

namespace internal {

#if WF_FW_LIBMVEC
// glibc's vector math library (libmvec, the x86-64 vector function ABI; pulled in by libm's linker
// script): two atan2 / exp per call, within 4 ulp of the scalar functions.
extern "C" __m128d _ZGVbN2vv_atan2(__m128d y, __m128d x);
extern "C" __m128d _ZGVbN2v_exp(__m128d x);

void Atan2Pairs(const double* y, const double* x, double* out, int n) {
  int i = 0;
  for (; i + 1 < n; i += 2) {
    _mm_storeu_pd(out + i, _ZGVbN2vv_atan2(_mm_loadu_pd(y + i), _mm_loadu_pd(x + i)));
  }
  if (i < n) out[i] = std::atan2(y[i], x[i]);
}
void ExpPairs(const double* x, double* out, int n) {
  int i = 0;
  for (; i + 1 < n; i += 2) _mm_storeu_pd(out + i, _ZGVbN2v_exp(_mm_loadu_pd(x + i)));
  if (i < n) out[i] = std::exp(x[i]);
}
#else
void Atan2Pairs(const double* y, const double* x, double* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}
void ExpPairs(const double* x, double* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = std::exp(x[i]);
}
#endif

}  // namespace internal

namespace {

// theta - psi for theta in (-pi, pi] and psi in [-pi, pi] (atan2's range), wrapped to (-pi, pi]
// with one correction instead of WrapAngle's remainder.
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

// WrapAngle for the hot loop: headings are in range after every step, so the common case skips
// std::remainder (about a fifth of a model step).
double WrapHeading(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  return angle_rad > -kPi && angle_rad <= kPi ? angle_rad : WrapAngle(angle_rad);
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
  Require(Finite(max_turn_on_spot_rad_s) && max_turn_on_spot_rad_s >= 0, p, "max_turn_on_spot_rad_s",
          max_turn_on_spot_rad_s, ">= 0");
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
// exp for both obstacle decays, the obstacles' atan2 and exp two at a time. The heading lies in (-pi, pi] after every Step, so differences need
// one correction (WrapDifference); a heading set from outside is wrapped once here.
double FajenWarrenModel::Acceleration(const WalkerState& state, const Eigen::Vector2d& to_goal,
                                      double d_g, std::span<const Obstacle> obstacles) const {
  const FajenWarrenOptions& o = options_;
  const double theta = WrapHeading(state.heading_rad);
  double acc = -o.b * state.heading_rate_rad_s;
  // Inside the tolerance the goal's bearing is meaningless; the walker only damps its turning.
  if (d_g > o.goal_tolerance_m) {
    const double psi_g = std::atan2(to_goal.y(), to_goal.x());
    acc -= GoalStiffness(d_g) * WrapDifference(theta, psi_g);
  }
  // Obstacles in blocks, so that atan2 and exp run two at a time (internal::Atan2Pairs).
  const double x = state.position_m.x(), y = state.position_m.y();
  constexpr int kBlock = 8;
  double dx[kBlock], dy[kBlock], d_o[kBlock], psi[kBlock], diff[kBlock], arg[kBlock], decay[kBlock];
  for (size_t first = 0; first < obstacles.size(); first += kBlock) {
    int n = 0;
    for (size_t i = first; i < obstacles.size() && i < first + kBlock; ++i) {
      const Obstacle& ob = obstacles[i];
      const double ox = ob.position_m.x() - x, oy = ob.position_m.y() - y;
      const double centre = std::sqrt(ox * ox + oy * oy);
      if (centre <= 0) continue;
      dx[n] = ox;
      dy[n] = oy;
      d_o[n] = std::max(0.0, centre - ob.radius_m);
      ++n;
    }
    internal::Atan2Pairs(dy, dx, psi, n);
    for (int i = 0; i < n; ++i) {
      diff[i] = WrapDifference(theta, psi[i]);
      arg[i] = -o.c3 * std::abs(diff[i]) - o.c4 * d_o[i];
    }
    internal::ExpPairs(arg, decay, n);
    for (int i = 0; i < n; ++i) acc += o.k_o * diff[i] * decay[i];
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
  if (stop && options_.max_turn_on_spot_rad_s > 0) {
    state.heading_rate_rad_s = std::clamp(state.heading_rate_rad_s, -options_.max_turn_on_spot_rad_s,
                                          options_.max_turn_on_spot_rad_s);
  }
  state.heading_rad = WrapHeading(state.heading_rad + dt * state.heading_rate_rad_s);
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
