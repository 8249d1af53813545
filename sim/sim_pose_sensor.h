// The simulator's implementation of navstack::PoseSensor: the avatar's true pose. What
// `localization: oracle` reads; every output of a run that uses it says "oracle".
#pragma once

#include <string>

#include "navstack/pose_sensor.h"
#include "sim/avatar.h"

namespace sim {

class SimPoseSensor : public navstack::PoseSensor {
 public:
  // `avatar` must outlive the sensor.
  explicit SimPoseSensor(const Avatar& avatar) : avatar_(avatar) {}
  navstack::PoseReading Read() const override;
  std::string name() const override { return "sim pose (ground truth)"; }

 private:
  const Avatar& avatar_;
};

}  // namespace sim
