// The haptic belt as the navigation stack drives it.
//
// A belt has N vibration motors around the front of the waist (default 6 over the front 180 degrees).
// A `BeltCommand` sets every motor at once: an intensity in [0, 1] and a pulse pattern. Implementations:
// the simulated belt (sim/), the network client of the belt's Raspberry Pi server, and a recording
// fake for tests. The stack must call Heartbeat() (or Send()) at least every 200 ms; a real belt turns
// every motor off when heartbeats stop for 500 ms.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace belt_model {

enum class Pulse {
  kSteady,      // continuous vibration
  kSlow,        // 2 Hz on/off
  kFast,        // 6 Hz on/off
  kDoubleTap,   // two short taps, pause
};

struct MotorState {
  double intensity = 0.0;  // [0, 1]
  Pulse pulse = Pulse::kSteady;
  bool operator==(const MotorState&) const = default;
};

// What the belt should do now. `motors.size()` equals the belt's motor count.
struct BeltCommand {
  enum class Kind {
    kCue,         // per-motor states as given
    kStop,        // the distinct "stop" pattern (all motors, double tap)
    kTurnAround,  // the "turn around" pattern (target behind)
    kOff,         // all motors off
  };
  Kind kind = Kind::kOff;
  std::vector<MotorState> motors;
  bool operator==(const BeltCommand&) const = default;
};

class Belt {
 public:
  virtual ~Belt() = default;
  // Number of motors; Send() requires commands of this size.
  virtual int motor_count() const = 0;
  // Applies `command` at time `now` (the caller's clock: sim time or steady time). Throws
  // wf::InputError for a command of the wrong size or an intensity outside [0, 1] (a kCue must have
  // motor_count() motors; kStop, kTurnAround and kOff may leave `motors` empty).
  void Send(const BeltCommand& command, std::chrono::nanoseconds now);
  // Keeps the current command alive without changing it.
  void Heartbeat(std::chrono::nanoseconds now) { DoHeartbeat(now); }
  virtual std::string name() const = 0;

 private:
  virtual void DoSend(const BeltCommand& command, std::chrono::nanoseconds now) = 0;
  virtual void DoHeartbeat(std::chrono::nanoseconds now) = 0;
};

}  // namespace belt_model
