#include "sim/sim_belt.h"

namespace sim {

void SimBelt::DoSend(const belt_model::BeltCommand& command, std::chrono::nanoseconds now) {
  current_ = command;
  last_message_ = now;
  timed_out_ = false;
  ++commands_sent_;
  avatar_.perception().Feel(command, now, avatar_.pose().heading_rad);
}

void SimBelt::Poll(std::chrono::nanoseconds now) {
  if (!last_message_ || timed_out_ || now - *last_message_ < kHeartbeatTimeout) return;
  timed_out_ = true;
  if (current_.kind != belt_model::BeltCommand::Kind::kOff) {
    current_ = belt_model::BeltCommand{};
    avatar_.perception().Feel(current_, now);
  }
}

}  // namespace sim
