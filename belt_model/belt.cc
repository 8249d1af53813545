#include "belt_model/belt.h"

#include <sstream>

#include "common/error.h"

namespace belt_model {

void Belt::Send(const BeltCommand& command, std::chrono::nanoseconds now) {
  const bool needs_motors = command.kind == BeltCommand::Kind::kCue;
  if ((needs_motors || !command.motors.empty()) &&
      static_cast<int>(command.motors.size()) != motor_count()) {
    std::ostringstream msg;
    msg << name() << ": command has " << command.motors.size() << " motors, the belt has "
        << motor_count();
    throw wf::InputError(msg.str());
  }
  for (size_t i = 0; i < command.motors.size(); ++i) {
    const double v = command.motors[i].intensity;
    if (!(v >= 0.0 && v <= 1.0)) {
      std::ostringstream msg;
      msg << name() << ": motors[" << i << "].intensity = " << v << ": must be in [0, 1]";
      throw wf::InputError(msg.str());
    }
  }
  DoSend(command, now);
}

}  // namespace belt_model
