#include "belt_model/motor_driver.h"

#include <cstdio>
#include <sstream>

#include "belt_model/belt_protocol.h"
#include "common/error.h"

namespace belt_model {

using namespace std::chrono_literals;

void MotorDriver::Apply(const std::vector<MotorState>& states) {
  if (static_cast<int>(states.size()) != motor_count()) {
    throw wf::InputError(name() + ": " + std::to_string(states.size()) + " motor states, the driver has " +
                         std::to_string(motor_count()) + " motors");
  }
  for (size_t i = 0; i < states.size(); ++i) {
    const double v = states[i].intensity;
    if (!(v >= 0.0 && v <= 1.0)) {
      std::ostringstream msg;
      msg << name() << ": motors[" << i << "].intensity = " << v << ": must be in [0, 1]";
      throw wf::InputError(msg.str());
    }
  }
  DoApply(states);
}

DryRunMotorDriver::DryRunMotorDriver(int motor_count, std::ostream& out) : out_(out) {
  if (motor_count < 1 || motor_count > protocol::kMaxMotors) {
    throw wf::InputError("dry-run driver: motor_count = " + std::to_string(motor_count) +
                         ": must be in [1, " + std::to_string(protocol::kMaxMotors) + "]");
  }
  states_.resize(static_cast<size_t>(motor_count));
}

void DryRunMotorDriver::DoApply(const std::vector<MotorState>& states) {
  if (printed_ && states == states_) return;
  states_ = states;
  printed_ = true;
  const double t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char line[64];
  std::snprintf(line, sizeof(line), "%9.3f motors:", t_s);
  out_ << line;
  for (const MotorState& s : states_) {
    std::snprintf(line, sizeof(line), " %.2f/%s", s.intensity,
                  s.intensity > 0.0 ? PulseName(s.pulse).c_str() : "off");
    out_ << line;
  }
  out_ << std::endl;
}

std::string PulseName(Pulse pulse) {
  switch (pulse) {
    case Pulse::kSteady: return "steady";
    case Pulse::kSlow: return "slow";
    case Pulse::kFast: return "fast";
    case Pulse::kDoubleTap: return "double-tap";
  }
  return "pulse_" + std::to_string(static_cast<int>(pulse));
}

Pulse ParsePulse(const std::string& text, const std::string& field) {
  for (Pulse p : {Pulse::kSteady, Pulse::kSlow, Pulse::kFast, Pulse::kDoubleTap}) {
    if (text == PulseName(p)) return p;
  }
  throw wf::InputError(field + " = \"" + text + "\": expected steady, slow, fast or double-tap");
}

bool PulseGateOn(Pulse pulse, std::chrono::nanoseconds t) {
  if (t < 0ns) return false;
  switch (pulse) {
    case Pulse::kSteady:
      return true;
    case Pulse::kSlow:
      return t % 500ms < 250ms;
    case Pulse::kFast: {
      // 6 Hz: a period of 1/6 s, on for the first half. Integer nanoseconds, exact over 6 periods.
      const int64_t in_second = (t % 1s).count();
      return (in_second * 12 / 1'000'000'000) % 2 == 0;
    }
    case Pulse::kDoubleTap: {
      const auto in_cycle = t % 1s;
      return in_cycle < 100ms || (in_cycle >= 200ms && in_cycle < 300ms);
    }
  }
  return false;
}

bool SoftPwmLevel(const MotorState& state, std::chrono::nanoseconds t,
                  std::chrono::nanoseconds period) {
  WF_DEMAND(period > 0ns);
  if (!(state.intensity > 0.0) || !PulseGateOn(state.pulse, t)) return false;
  const double phase = static_cast<double>((t % period).count()) / static_cast<double>(period.count());
  return phase < state.intensity;
}

}  // namespace belt_model
