// The belt of the simulated walker: commands go straight to the avatar's cue perception (what the
// person feels), stamped with the caller's sim time and the body's heading at that moment. Like the real belt it turns the motors off when
// no message arrives for 500 ms; the sim loop must call Poll(now) for that to happen. Not thread-safe.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "belt_model/belt.h"
#include "sim/avatar.h"

namespace sim {

class SimBelt : public belt_model::Belt {
 public:
  static constexpr std::chrono::milliseconds kHeartbeatTimeout{500};

  // `avatar` must outlive the belt.
  explicit SimBelt(Avatar& avatar) : avatar_(avatar) {}

  int motor_count() const override { return avatar_.geometry().motor_count(); }
  std::string name() const override { return "sim belt"; }

  // Turns the motors off (the person feels kOff) if the last message is older than the timeout.
  void Poll(std::chrono::nanoseconds now);
  const belt_model::BeltCommand& current() const { return current_; }
  long commands_sent() const { return commands_sent_; }
  bool timed_out() const { return timed_out_; }

 private:
  void DoSend(const belt_model::BeltCommand& command, std::chrono::nanoseconds now) override;
  void DoHeartbeat(std::chrono::nanoseconds now) override { last_message_ = now; }

  Avatar& avatar_;
  belt_model::BeltCommand current_;
  std::optional<std::chrono::nanoseconds> last_message_;
  long commands_sent_ = 0;
  bool timed_out_ = false;
};

}  // namespace sim
