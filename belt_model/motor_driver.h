// What the belt server drives: N vibration motors, each an intensity in [0, 1] and a pulse pattern.
//
// Implementations: DryRunMotorDriver (prints motor states; for the rig without a belt and for
// `--dry-run`), the libgpiod driver (gpio_motor_driver.h) and recording fakes in tests.
// Apply() validates, then calls the private DoApply(). Drivers are used from one thread (the server's);
// a driver that runs its own threads (GPIO PWM) hides that behind Apply().
#pragma once

#include <chrono>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "belt_model/belt.h"

namespace belt_model {

class MotorDriver {
 public:
  virtual ~MotorDriver() = default;
  virtual int motor_count() const = 0;
  virtual std::string name() const = 0;
  // Sets every motor. Throws wf::InputError unless states.size() == motor_count() and every
  // intensity is in [0, 1].
  void Apply(const std::vector<MotorState>& states);
  void AllOff() { Apply(std::vector<MotorState>(static_cast<size_t>(motor_count()))); }

 private:
  virtual void DoApply(const std::vector<MotorState>& states) = 0;
};

// Prints "<seconds since start> motors: 0.50/steady 0.00/off ..." to `out` whenever the states change.
class DryRunMotorDriver : public MotorDriver {
 public:
  DryRunMotorDriver(int motor_count, std::ostream& out);  // motor_count in [1, 16], else InputError
  int motor_count() const override { return static_cast<int>(states_.size()); }
  std::string name() const override { return "dry-run driver"; }

 private:
  void DoApply(const std::vector<MotorState>& states) override;
  std::vector<MotorState> states_;
  std::ostream& out_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  bool printed_ = false;
};

// "steady", "slow", "fast", "double-tap"; ParsePulse throws wf::InputError naming `field`.
std::string PulseName(Pulse pulse);
Pulse ParsePulse(const std::string& text, const std::string& field);

// Pulse patterns in time since the pattern started: kSteady always on; kSlow 2 Hz (250 ms on, 250 ms
// off); kFast 6 Hz (83 ms on, 83 ms off); kDoubleTap 100 ms on, 100 ms off, 100 ms on, 700 ms off.
bool PulseGateOn(Pulse pulse, std::chrono::nanoseconds since_pattern_start);

// Software PWM: whether a motor's line is high at `since_pattern_start`, for a PWM period `period`.
// High for the first intensity * period of each period while the pulse gate is on.
bool SoftPwmLevel(const MotorState& state, std::chrono::nanoseconds since_pattern_start,
                  std::chrono::nanoseconds period);

}  // namespace belt_model
