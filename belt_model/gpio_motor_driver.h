// Motors on GPIO lines through libgpiod, with software PWM: one line per motor, driving the gate of
// the motor's transistor. The only file that sees libgpiod is gpio_motor_driver.cc.
//
// A PWM thread owned by the driver ticks every pwm_period / pwm_steps and sets each line from
// SoftPwmLevel() (motor_driver.h); Apply() hands it new states under a mutex. Destruction drives every
// line low and releases it. Not a real-time driver: on a loaded Pi the duty cycle jitters by a tick or
// so, which a vibration motor does not show.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "belt_model/motor_driver.h"

namespace belt_model {

struct GpioLine {
  std::string chip;     // "gpiochip0", "/dev/gpiochip0", "0" or a chip label (gpiod_chip_open_lookup)
  unsigned offset = 0;  // line offset on that chip
  bool operator==(const GpioLine&) const = default;
};

// "CHIP:LINE,CHIP:LINE,..." (e.g. "gpiochip0:17,gpiochip0:27"); one entry per motor, in motor order.
// Throws wf::InputError naming `field` for anything else (empty, no colon, non-numeric line,
// duplicates, more than 16 lines).
std::vector<GpioLine> ParseGpioLines(std::string_view text, std::string_view field);

struct GpioDriverOptions {
  std::vector<GpioLine> lines;
  std::chrono::microseconds pwm_period{10000};  // [1 ms, 100 ms]; 100 Hz default
  int pwm_steps = 20;                           // [2, 100] duty-cycle levels per period
  bool active_low = false;                      // line low = motor on
  // Throws wf::InputError naming the field: `gpio.pwm_steps = 1: must be in [2, 100]`.
  void Validate() const;
};

// Opens and requests every line as an output (low). Throws wf::InputError for invalid options and
// wf::EnvironmentError naming the chip and line when a chip cannot be opened or a line requested
// (absent, busy, no permission).
std::unique_ptr<MotorDriver> CreateGpioMotorDriver(const GpioDriverOptions& options);

}  // namespace belt_model
