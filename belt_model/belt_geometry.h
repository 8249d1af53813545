// Where the belt's motors sit around the waist.
//
// Angles are in the body frame, measured counter-clockwise seen from above: 0 = straight ahead,
// positive = to the walker's left, negative = right. Motors are ordered by increasing angle, so with the
// default six motors (-75, -45, -15, 15, 45, 75 degrees over the front 180 degrees) motor 0 is the
// rightmost. Immutable after construction; thread-safe.
#pragma once

#include <vector>

namespace belt_model {

// Wraps an angle to (-pi, pi], radians. Shared by the geometry, the cue policies and the perception model.
double WrapAngle(double angle_rad);

struct BeltGeometryOptions {
  std::vector<double> motor_angles_deg = {-75, -45, -15, 15, 45, 75};
  // Throws wf::InputError naming the field: between 1 and 16 motors, each in [-180, 180], strictly
  // increasing, e.g. `belt.motor_angles_deg has 0 motors: must be in [1, 16]`.
  void Validate() const;
};

// Two neighbouring motors and how to share a cue between them (tactile funnelling).
struct MotorPair {
  int low = 0;          // motor with the smaller angle
  int high = 0;         // motor with the larger angle (== low outside the span)
  double weight_high = 0.0;  // [0, 1]: share of the cue on `high`
};

class BeltGeometry {
 public:
  // Throws wf::InputError for invalid options.
  explicit BeltGeometry(const BeltGeometryOptions& options = {});

  int motor_count() const { return static_cast<int>(angles_rad_.size()); }
  double motor_angle_rad(int motor) const { return angles_rad_.at(motor); }
  const std::vector<double>& motor_angles_rad() const { return angles_rad_; }
  double min_angle_rad() const { return angles_rad_.front(); }
  double max_angle_rad() const { return angles_rad_.back(); }

  // Motor whose angle is closest to `angle_rad` (wrapped to (-pi, pi]); ties go to the lower index.
  int NearestMotor(double angle_rad) const;
  // The pair that brackets `angle_rad` with linear weights by angle; outside the span of the motors,
  // the outermost motor alone.
  MotorPair Bracket(double angle_rad) const;

 private:
  std::vector<double> angles_rad_;
};

}  // namespace belt_model
