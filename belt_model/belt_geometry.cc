#include "belt_model/belt_geometry.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "common/error.h"

namespace belt_model {
double WrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

void BeltGeometryOptions::Validate() const {
  const size_t n = motor_angles_deg.size();
  if (n < 1 || n > 16) {
    std::ostringstream msg;
    msg << "belt.motor_angles_deg has " << n << " motors: must be in [1, 16]";
    throw wf::InputError(msg.str());
  }
  for (size_t i = 0; i < n; ++i) {
    const double a = motor_angles_deg[i];
    std::ostringstream msg;
    msg << "belt.motor_angles_deg[" << i << "] = " << a << ": ";
    if (!(a >= -180 && a <= 180)) throw wf::InputError(msg.str() + "must be in [-180, 180]");
    if (i > 0 && !(a > motor_angles_deg[i - 1])) {
      throw wf::InputError(msg.str() + "must be greater than the previous motor's angle");
    }
  }
}

BeltGeometry::BeltGeometry(const BeltGeometryOptions& options) {
  options.Validate();
  for (double deg : options.motor_angles_deg) angles_rad_.push_back(deg * std::numbers::pi / 180.0);
}

int BeltGeometry::NearestMotor(double angle_rad) const {
  const double a = WrapAngle(angle_rad);
  int best = 0;
  double best_err = 1e9;
  for (int i = 0; i < motor_count(); ++i) {
    const double err = std::abs(WrapAngle(a - angles_rad_[i]));
    if (err < best_err - 1e-12) {
      best_err = err;
      best = i;
    }
  }
  return best;
}

MotorPair BeltGeometry::Bracket(double angle_rad) const {
  const double a = WrapAngle(angle_rad);
  const int n = motor_count();
  if (a <= angles_rad_.front()) return {0, 0, 0.0};
  if (a >= angles_rad_.back()) return {n - 1, n - 1, 0.0};
  for (int i = 0; i + 1 < n; ++i) {
    if (a <= angles_rad_[i + 1]) {
      const double w = (a - angles_rad_[i]) / (angles_rad_[i + 1] - angles_rad_[i]);
      return {i, i + 1, w};
    }
  }
  return {n - 1, n - 1, 0.0};
}

}  // namespace belt_model
